// resize_on_huge_pages is a resize: the size, zero values and kept contents, huge pages or not.
#include "core/huge_pages.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace skinspace {
namespace {

TEST(HugePages, ResizeGivesZerosOfTheSizeAndKeepsContents) {
    for (size_t n : {size_t(0), size_t(1), size_t(1000), size_t(3) << 20}) {  // up to 12 MiB of floats
        std::vector<float> v;
        resize_on_huge_pages(v, n);
        ASSERT_EQ(v.size(), n);
        for (float x : v) ASSERT_EQ(x, 0.0f);
        if (n) v.back() = 7.0f;
        resize_on_huge_pages(v, n + 5);  // grows as resize does, keeping what was there
        ASSERT_EQ(v.size(), n + 5);
        if (n) EXPECT_EQ(v[n - 1], 7.0f);
        EXPECT_EQ(v[n + 4], 0.0f);
    }
    advise_huge_pages(nullptr, 1 << 22);  // nothing to advise: no effect, no crash
    alignas(64) char small[64];
    advise_huge_pages(small, sizeof small);  // under 2 MiB: nothing
}

}  // namespace
}  // namespace skinspace
