// Tests for src/color/observer.h and src/color/illuminant.h: the CIE tables load by name, unknown
// names fail with the valid list, and the tables obey the CIE normalisations.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "color/illuminant.h"
#include "color/observer.h"

namespace skinspace {
namespace {

const char* const kAllIlluminants[] = {"D65", "D50", "A", "FL2", "FL7", "FL11",
                                         "LED-B1", "LED-B2", "LED-B3", "LED-B4", "LED-B5", "LED-V1"};

TEST(Observer, LoadsBothStandardObserversByKeyAndAlias) {
    for (const char* name : {"2", "cie1931_2deg", "10", "CIE1964_10deg"}) {
        const Observer obs = load_observer(name);
        EXPECT_EQ(obs.wavelength_nm.size(), 471u) << name;
        EXPECT_DOUBLE_EQ(obs.wavelength_nm.front(), 360.0) << name;
        EXPECT_DOUBLE_EQ(obs.wavelength_nm.back(), 830.0) << name;
    }
    EXPECT_EQ(load_observer("cie1931_2deg").key, "2");
    EXPECT_EQ(load_observer("10").key, "10");
}

TEST(Observer, YbarPeaksAtOneNear555nm) {
    // CIE normalisation: ybar(555 nm) = 1 (2-degree: 1.000000; 10-degree: 0.997, peak 1 at 557).
    const Observer obs2 = load_observer("2");
    EXPECT_NEAR(obs2.at(555.0).y(), 1.0, 1e-6);
    const Observer obs10 = load_observer("10");
    EXPECT_NEAR(obs10.at(557.0).y(), 1.0, 1e-3);
}

TEST(Observer, EqualEnergyWhiteIsAtOneThird) {
    // Equal-energy illuminant E has chromaticity (1/3, 1/3) by construction of the CIE
    // observers: the three CMF sums over 360-830 nm agree to a few 1e-4 (measured: the 1 nm
    // 2-degree table's zbar sum is 3.3e-4 above its ybar sum).
    constexpr double kTol = 5e-4;
    for (const char* name : {"2", "10"}) {
        const Observer obs = load_observer(name);
        double sx = 0, sy = 0, sz = 0;
        for (size_t i = 0; i < obs.wavelength_nm.size(); ++i) {
            sx += obs.xbar[i];
            sy += obs.ybar[i];
            sz += obs.zbar[i];
        }
        EXPECT_NEAR(sx / sy, 1.0, kTol) << "observer " << name;
        EXPECT_NEAR(sz / sy, 1.0, kTol) << "observer " << name;
    }
}

TEST(Observer, InterpolatesAndIsZeroOutsideTable) {
    const Observer obs = load_observer("2");
    const Eigen::Vector3d a = obs.at(500.0), b = obs.at(501.0), mid = obs.at(500.5);
    EXPECT_NEAR(mid.x(), 0.5 * (a.x() + b.x()), 1e-15);
    EXPECT_EQ(obs.at(359.0), Eigen::Vector3d::Zero());
    EXPECT_EQ(obs.at(900.0), Eigen::Vector3d::Zero());
}

TEST(Observer, UnknownNameListsValidNames) {
    try {
        load_observer("5");
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("'5'"), std::string::npos) << what;
        EXPECT_NE(what.find("2 (CIE 1931"), std::string::npos) << what;
        EXPECT_NE(what.find("10 (CIE 1964"), std::string::npos) << what;
    }
}

TEST(Illuminant, AllTwelveLoadByNameOn5nmGrid) {
    for (const char* name : kAllIlluminants) {
        const Illuminant ill = load_illuminant(name);
        EXPECT_EQ(ill.name, name);
        ASSERT_EQ(ill.wavelength_nm.size(), 81u) << name;
        EXPECT_DOUBLE_EQ(ill.wavelength_nm.front(), 380.0) << name;
        EXPECT_DOUBLE_EQ(ill.wavelength_nm.back(), 780.0) << name;
    }
    EXPECT_EQ(illuminant_names().size(), 12u);
    EXPECT_EQ(load_illuminant("d65").name, "D65");  // case-insensitive
}

TEST(Illuminant, DAndASeriesAreOneHundredAt560nm) {
    for (const char* name : {"D65", "D50", "A"})
        EXPECT_NEAR(load_illuminant(name).at(560.0), 100.0, 1e-9) << name;
}

TEST(Illuminant, LinearBetweenRowsExactAtRowsZeroOutside) {
    const Illuminant d65 = load_illuminant("D65");
    EXPECT_DOUBLE_EQ(d65.at(380.0), d65.relative_power.front());
    EXPECT_DOUBLE_EQ(d65.at(780.0), d65.relative_power.back());
    EXPECT_DOUBLE_EQ(d65.at(500.0), d65.relative_power[24]);
    EXPECT_NEAR(d65.at(502.0), 0.6 * d65.relative_power[24] + 0.4 * d65.relative_power[25], 1e-12);
    EXPECT_EQ(d65.at(379.0), 0.0);
    EXPECT_EQ(d65.at(781.0), 0.0);
}

TEST(Illuminant, UnknownNameListsValidNames) {
    try {
        load_illuminant("D75");
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("'D75'"), std::string::npos) << what;
        for (const char* name : kAllIlluminants)
            EXPECT_NE(what.find(name), std::string::npos) << name << " missing in: " << what;
    }
}

}  // namespace
}  // namespace skinspace
