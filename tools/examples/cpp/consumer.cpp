// Inverts three skin colours with the shipped default table and forwards the result back.
// Prints one line per colour; exits non-zero when a colour does not close (a smoke test).
#include <cmath>
#include <cstdio>
#include <vector>

#include <skinspace/inverse/inverter.h>

int main() {
    using namespace skinspace;
    InverterSetup setup;
    setup.method = parse_inverse_method("flann");
    const auto inverter = make_inverter(setup);  // the default table, found under <prefix>/share/skinspace
    const std::vector<float> rgb = {0.45f, 0.30f, 0.24f, 0.30f, 0.18f, 0.12f, 0.12f, 0.07f, 0.05f};
    std::vector<InverseResult> out(3);
    inverter->invert(rgb.data(), 3, out.data());
    int bad = 0;
    for (int i = 0; i < 3; ++i) {
        const ForwardColor c = inverter->forward().color(out[i].params);
        const double r = out[i].occlusion * c.rgb_linear[0];
        std::printf("rgb %.3f %.3f %.3f -> melanin %.4f blood %.4f o %.3f residual %.4f dE00 (R back %.4f)\n",
                    rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], out[i].params.melanin, out[i].params.blood,
                    out[i].occlusion, out[i].residual_de00, r);
        bad += !(out[i].residual_de00 < 0.1);
    }
    return bad;
}
