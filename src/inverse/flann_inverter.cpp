// Method flann: kNN over the table colours + the staged fit (InverseMap::invert_batch).
#include "inverse/inverter.h"

namespace skinspace {

namespace {

class FlannInverter final : public Inverter {
public:
    FlannInverter(const InverterSetup& setup, InverterTables tables) : Inverter(setup, std::move(tables)) {}
    InverseMethod method() const override { return InverseMethod::flann; }
    bool has_uncertainty() const override { return m_setup.inverse.uncertainty; }
    void invert(const float* rgb, size_t n, InverseResult* out, InverterStats* stats) const override {
        table_inverse()->invert_batch(rgb, n, out);
        if (stats) stats->colors += n;
    }
};

}  // namespace

std::unique_ptr<Inverter> make_flann_inverter(const InverterSetup& setup, InverterTables tables) {
    return std::unique_ptr<Inverter>(new FlannInverter(setup, std::move(tables)));
}

}  // namespace skinspace
