// skinspace.Table (py_table.h): forward, spectrum, invert and the binding.
#include "py_table.h"

#include "color/cielab.h"

namespace skinspace::python {

// Occlusion: None (1 everywhere), a scalar, or N values in [0, 1].
std::vector<double> occlusion_of(const py::object& occlusion, size_t n) {
    std::vector<double> o(n, 1.0);
    if (occlusion.is_none()) return o;
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(occlusion);
    if (!a) throw std::invalid_argument("occlusion must be None, a number or an array of N numbers");
    if (a.size() == 1) std::fill(o.begin(), o.end(), a.data()[0]);
    else if (size_t(a.size()) == n) std::copy(a.data(), a.data() + n, o.begin());
    else throw std::invalid_argument("occlusion has " + std::to_string(a.size()) + " values for " + std::to_string(n) + " rows");
    for (size_t i = 0; i < n; ++i)
        if (!(o[i] >= 0 && o[i] <= 1))
            throw std::invalid_argument("occlusion[" + std::to_string(i) + "] = " + std::to_string(o[i]) +
                                        " is outside [0, 1] (rgb = o * albedo(params))");
    return o;
}

std::vector<SkinParams> params_of(const FloatArray& p) {
    const size_t n = rows_of(p, kParamCount, "params");
    std::vector<SkinParams> out(n);
    const float* d = p.data();
    for (size_t i = 0; i < n; ++i)
        out[i] = SkinParams{d[5 * i], d[5 * i + 1], d[5 * i + 2], d[5 * i + 3], d[5 * i + 4]};
    return out;
}

py::dict Table::forward(const FloatArray& params, const py::object& occlusion) const {
    const std::vector<SkinParams> p = params_of(params);
    const size_t n = p.size();
    const std::vector<double> o = occlusion_of(occlusion, n);
    auto xyz = new_array<double>(n, 3), lab = new_array<double>(n, 3), rgb = new_array<double>(n, 3);
    auto clamped = new_array<bool>(n);
    double *px = xyz.mutable_data(), *pl = lab.mutable_data(), *pr = rgb.mutable_data();
    bool* pc = clamped.mutable_data();
    {
        py::gil_scoped_release release;
        std::vector<ForwardColor> c(n);
        m_forward->colors(p.data(), n, c.data());
        const Eigen::Vector3d white = m_forward->white_xyz();
        for (size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d x = o[i] * c[i].xyz, r = o[i] * c[i].rgb_linear;
            const Eigen::Vector3d l = o[i] == 1.0 ? c[i].lab : xyz_to_lab(x, white);
            for (int k = 0; k < 3; ++k) px[3 * i + k] = x[k], pr[3 * i + k] = r[k], pl[3 * i + k] = l[k];
            pc[i] = c[i].clamped;
        }
    }
    py::dict d;
    d["xyz"] = xyz;
    d["lab"] = lab;
    d["rgb_linear"] = rgb;
    d["clamped"] = clamped;
    return d;
}

py::array_t<float> Table::spectrum(const FloatArray& params, const py::object& occlusion) const {
    const std::vector<SkinParams> p = params_of(params);
    const size_t n = p.size(), w = m_forward->table().wavelengths();
    const std::vector<double> o = occlusion_of(occlusion, n);
    auto out = new_array<float>(n, long(w));
    float* s = out.mutable_data();
    py::gil_scoped_release release;
    m_forward->spectra(p.data(), n, s);
    for (size_t i = 0; i < n; ++i)
        if (o[i] != 1.0)
            for (size_t k = 0; k < w; ++k) s[i * w + k] = float(o[i] * s[i * w + k]);
    return out;
}

InverterSetup Table::setup(const std::string& method, const std::string& refine, std::optional<double> unoccluded_prior,
                           const py::object& mlp) const {
    InverterSetup setup;
    setup.method = parse_inverse_method(method);
    setup.refine = parse_cache_refine(refine);
    if (unoccluded_prior) {
        if (!(*unoccluded_prior >= 0 && *unoccluded_prior < 1))
            throw std::invalid_argument("unoccluded_prior = " + std::to_string(*unoccluded_prior) +
                                        " is outside [0, 1) (None: the prior's own)");
        setup.inverse.unoccluded_override = *unoccluded_prior;
    }
    setup.table_path = m_path;
    if (!mlp.is_none()) setup.mlp_path = py::str(mlp).cast<std::string>();
    return setup;
}

py::dict Table::invert(const FloatArray& rgb, const std::string& method, const std::string& refine,
                std::optional<double> unoccluded_prior, const py::object& mlp) const {
    const size_t n = rows_of(rgb, 3, "rgb_linear");
    const InverterSetup s = setup(method, refine, unoccluded_prior, mlp);
    auto params = new_array<double>(n, kParamCount), unc = new_array<double>(n, kFitDims);
    auto occl = new_array<double>(n), residual = new_array<double>(n);
    auto gamut = new_array<bool>(n);
    double *pp = params.mutable_data(), *pu = unc.mutable_data(), *po = occl.mutable_data(),
           *pr = residual.mutable_data();
    bool* pg = gamut.mutable_data();
    const float* in = rgb.data();
    {
        py::gil_scoped_release release;
        const Inverter& inv = inverter(s);
        // In chunks into one reused buffer: the results go straight into the numpy arrays and
        // the InverseResult scratch stays small and warm (one colour's result does not depend
        // on its chunk).
        constexpr size_t kChunk = size_t(1) << 16;
        std::vector<InverseResult> res(std::min(n, kChunk));
        for (size_t i0 = 0; i0 < n; i0 += kChunk) {
            const size_t m = std::min(kChunk, n - i0);
            inv.invert(in + 3 * i0, m, res.data());
#pragma omp parallel for schedule(static)
            for (long jj = 0; jj < long(m); ++jj) {
                const size_t j = size_t(jj), i = i0 + j;
                const InverseResult& r = res[j];
                const ParamArray a = params_to_array(r.params);
                for (int d = 0; d < kParamCount; ++d)
                    pp[kParamCount * i + d] = a[size_t(d)], pu[kFitDims * i + d] = r.uncertainty[size_t(d)];
                pu[kFitDims * i + kParamCount] = r.occlusion_uncertainty;
                po[i] = r.occlusion;
                pr[i] = r.residual_de00;
                pg[i] = r.in_gamut;
            }
        }
    }
    py::dict d;
    d["params"] = params;
    d["occlusion"] = occl;
    d["residual_de00"] = residual;
    d["in_gamut"] = gamut;
    d["uncertainty"] = unc;
    return d;
}

const Inverter& Table::inverter(const InverterSetup& setup) const {
    std::lock_guard<std::mutex> lock(m_mutex);
    const auto key = std::make_tuple(int(setup.method), int(setup.refine),
                                     setup.inverse.unoccluded_override, setup.mlp_path);
    auto it = m_inverters.find(key);
    if (it != m_inverters.end()) return *it->second;
    InverterTables tables{m_forward, nullptr, nullptr};
    for (const auto& [k, v] : m_inverters)
        if (std::get<2>(k) == setup.inverse.unoccluded_override && v->table_inverse()) {
            tables.inverse = v->tables().inverse;
            if (setup.method == InverseMethod::cache) tables.cache = v->tables().cache;
        }
    return *(m_inverters[key] = make_inverter(setup, tables));
}

void bind_table(py::module_& m) {
    py::class_<Table>(m, "Table", "A baked skinspace table (HDF5) and its forward / inverse maps.")
        .def(py::init<const py::object&>(), py::arg("path") = py::none(),
             "Loads the table at `path` (default: the shipped lut/default.h5).")
        .def_property_readonly("path", &Table::path, "The table file.")
        .def_property_readonly("wavelengths_nm", &Table::wavelengths_nm, "Wavelengths of the spectra, nm (W,).")
        .def("_info_json", &Table::info_json)
        .def("forward", &Table::forward, py::arg("params"), py::arg("occlusion") = py::none(),
             "params (N, 5): melanin, eumelanin_ratio, blood, oxygenation, thickness_um (natural units;\n"
             "clamped to the table's ranges, flagged in 'clamped'); occlusion: None (1), a number or (N,)\n"
             "in [0, 1]. Returns a dict of (N, 3) arrays 'xyz' (Y = 1 white), 'lab' (D65 white),\n"
             "'rgb_linear' (linear Rec.709) of o * albedo, and 'clamped' (N,).")
        .def("spectrum", &Table::spectrum, py::arg("params"), py::arg("occlusion") = py::none(),
             "Reflectance o * R(params) on wavelengths_nm: float32 (N, W).")
        .def("invert", &Table::invert, py::arg("rgb_linear"), py::arg("method") = "flann",
             py::arg("refine") = "untrusted", py::arg("unoccluded_prior") = py::none(), py::arg("mlp") = py::none(),
             "rgb_linear (N, 3), linear Rec.709 (D65) albedo -> dict: 'params' (N, 5) natural units,\n"
             "'occlusion' (N,), 'residual_de00' (N,) CIEDE2000 of the fit, 'in_gamut' (N,) bool,\n"
             "'uncertainty' (N, 6) (the five parameters, then occlusion; zeros for mlp).\n"
             "method: 'flann' (kNN + fit), 'cache' (RGB-cube cache: <table>.cache, built and saved\n"
             "on first use), 'mlp' (the network's encoder; weights `mlp` or <table stem>_mlp.bin).\n"
             "refine: cache: when the fit runs (never | untrusted | always); mlp: always = fit from\n"
             "the encoder. unoccluded_prior: prior odds of o = 1 (flann, cache;\n"
             "None: the prior's own, 0.5 in the typical box). Bad colours (NaN,\n"
             "negative, zero) come out flagged in_gamut False, never raise. The GIL is released.")
        .def("invert_image", &table_invert_image, py::arg("input"), py::arg("output"), py::arg("method") = "cache",
             py::arg("colorspace") = py::none(), py::arg("mask") = py::none(), py::arg("refine") = "untrusted",
             py::arg("unoccluded_prior") = py::none(),
             "Inverts an image file (EXR, PNG, JPEG, TIFF) into a maps EXR, as `skinspace invert IMAGE -o\n"
             "OUTPUT`, with this table (its inverters are reused across calls). Returns the summary dict.")
        .def("reconstruct", &table_reconstruct, py::arg("maps"), py::arg("output"), py::arg("bands") = py::none(),
             py::arg("illuminants") = py::none(), py::arg("keep_occlusion") = true, py::arg("colorspace") = py::none(),
             "A maps EXR -> an albedo EXR (and bands / illuminant renders), as `skinspace reconstruct`.");
}

}  // namespace skinspace::python
