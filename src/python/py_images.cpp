// Image-level calls of skinspace.Table (invert_image, reconstruct), the colour of spectra, and
// the MLP weights as numpy arrays (the portable export).
#include <cmath>

#include <omp.h>

#include "color/cielab.h"
#include "color/color_matcher.h"
#include "color/srgb.h"
#include "image/exr_layers.h"
#include "image/reconstruct.h"
#include "image/texture_invert.h"
#include "mlp/skin_mlp.h"
#include "py_table.h"

namespace skinspace::python {

namespace {

std::string opt_str(const py::object& o) { return o.is_none() ? std::string() : py::str(o).cast<std::string>(); }

template <typename T>
py::array_t<T> to_array(const std::vector<T>& v) {
    auto a = new_array<T>(v.size());
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

// The colour of spectra sampled on `wavelengths_nm` (N x W reflectances): XYZ (Y = 1 white),
// CIELAB (white of the same illuminant) and linear Rec.709 (the D65 matrix, no adaptation).
py::dict color(const py::array_t<double, py::array::c_style | py::array::forcecast>& wavelengths_nm,
               const py::array_t<double, py::array::c_style | py::array::forcecast>& reflectance,
               const std::string& illuminant, const std::string& observer) {
    if (wavelengths_nm.ndim() != 1) throw std::invalid_argument("wavelengths_nm must be 1-D (W,)");
    const long w = long(wavelengths_nm.shape(0));
    const bool one = reflectance.ndim() == 1;
    if (!(one ? reflectance.shape(0) == w : reflectance.ndim() == 2 && reflectance.shape(1) == w))
        throw std::invalid_argument("reflectance must have shape (N, " + std::to_string(w) + ") or (" +
                                    std::to_string(w) + ",) to match wavelengths_nm");
    const size_t n = one ? 1 : size_t(reflectance.shape(0));
    std::vector<double> wl(wavelengths_nm.data(), wavelengths_nm.data() + w);
    auto xyz = new_array<double>(n, 3), lab = new_array<double>(n, 3), rgb = new_array<double>(n, 3);
    double *px = xyz.mutable_data(), *pl = lab.mutable_data(), *pr = rgb.mutable_data();
    const double* r = reflectance.data();
    {
        py::gil_scoped_release release;
        const ColorMatcher matcher(wl, illuminant, observer);
        for (size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d x = matcher.xyz(r + i * size_t(w), size_t(w));
            const Eigen::Vector3d l = xyz_to_lab(x, matcher.white_xyz()), c = xyz_to_linear_srgb(x);
            for (int k = 0; k < 3; ++k) px[3 * i + k] = x[k], pl[3 * i + k] = l[k], pr[3 * i + k] = c[k];
        }
    }
    py::dict d;
    d["xyz"] = xyz;
    d["lab"] = lab;
    d["rgb_linear"] = rgb;
    return d;
}

// Every array of an MLP weights file, by name, for export (skinspace.export_mlp_npz).
py::dict mlp_arrays(const py::object& path, const py::object& table) {
    const std::string p = path.is_none() ? mlp_path_for(default_table_path()) : py::str(path).cast<std::string>();
    std::unique_ptr<SkinMlp> m;
    {
        py::gil_scoped_release release;
        m = std::make_unique<SkinMlp>(SkinMlp::load(p, table.is_none() ? nullptr : &table.cast<const Table&>().forward_map()->table()));
    }
    py::dict d;
    for (const auto& [name, net] : {std::pair<const char*, const DenseNet<float>*>{"encoder", &m->encoder},
                                    std::pair<const char*, const DenseNet<float>*>{"decoder", &m->decoder}}) {
        for (int l = 0; l < net->layers(); ++l) {
            const auto W = net->W(l);
            auto wa = new_array<float>(size_t(W.rows()), long(W.cols()));
            for (long r = 0; r < W.rows(); ++r)
                for (long c = 0; c < W.cols(); ++c) wa.mutable_data()[r * W.cols() + c] = W(r, c);
            const auto b = net->b(l);
            d[py::str(std::string(name) + "_W" + std::to_string(l))] = wa;
            d[py::str(std::string(name) + "_b" + std::to_string(l))] = to_array(std::vector<float>(b.data(), b.data() + b.size()));
        }
    }
    const MlpScaling& s = m->scaling;
    auto arr = [](const auto& a) { return to_array(std::vector<double>(a.begin(), a.end())); };
    d["in_mean"] = arr(s.in_mean);
    d["in_scale"] = arr(s.in_scale);
    d["out_lo"] = arr(s.out_lo);
    d["out_hi"] = arr(s.out_hi);
    d["box_lo"] = arr(s.box_lo);
    d["box_hi"] = arr(s.box_hi);
    d["dec_mean"] = arr(s.dec_mean);
    d["dec_scale"] = arr(s.dec_scale);
    std::vector<int32_t> warps;
    for (Warp x : m->warp) warps.push_back(int32_t(x));
    d["warp"] = to_array(warps);  // 0 linear, 1 sqrt, 2 cbrt, 3 quartic root (u = value^(1/k))
    d["invalid_params"] = arr(m->invalid_params);
    d["wavelengths_nm"] = to_array(m->wavelengths_nm);
    d["mean_ln_r"] = to_array(m->mean_ln_r);
    const size_t W = m->mean_ln_r.size();
    auto basis = new_array<float>(size_t(m->components()), long(W));
    std::copy(m->basis.begin(), m->basis.end(), basis.mutable_data());
    d["basis"] = basis;
    d["table_id"] = m->table_id;
    d["table_created"] = m->table_created;
    d["training_options"] = m->provenance.options;
    d["code_version"] = m->provenance.code_version;
    return d;
}

}  // namespace

py::dict table_invert_image(const Table& t, const std::string& input, const std::string& output,
                            const std::string& method, const py::object& colorspace, const py::object& mask,
                            const std::string& refine, std::optional<double> unoccluded_prior) {
    const InverterSetup setup = t.setup(method, refine, unoccluded_prior, py::none());
    TextureInvertOptions o;
    o.color_space = opt_str(colorspace);
    o.mask_path = opt_str(mask);
    o.table_path = t.path();
    o.progress = false;
    TextureInvertSummary s;
    {
        py::gil_scoped_release release;
        set_exr_threads(omp_get_max_threads());
        s = invert_texture(t.inverter(setup), input, output, o);
    }
    py::dict d;
    d["width"] = s.width;
    d["height"] = s.height;
    d["source_colorspace"] = s.source_color_space;
    d["pixels"] = s.pixels;
    d["inverted"] = s.inverted;
    d["in_gamut"] = s.in_gamut;
    d["non_finite"] = s.non_finite;
    d["non_positive"] = s.non_positive;
    d["residual_median_de00"] = s.residual_median_de00;
    d["residual_p99_de00"] = s.residual_p99_de00;
    d["seconds"] = py::dict(py::arg("read") = s.seconds_read, py::arg("convert") = s.seconds_convert,
                            py::arg("invert") = s.seconds_invert, py::arg("write") = s.seconds_write);
    return d;
}

void table_reconstruct(const Table& t, const std::string& maps, const std::string& output, const py::object& bands,
                       const py::object& illuminants, bool keep_occlusion, const py::object& colorspace) {
    ReconstructOptions o;
    if (!bands.is_none()) o.bands_nm = bands.cast<std::vector<double>>();
    if (!illuminants.is_none()) o.illuminants = illuminants.cast<std::vector<std::string>>();
    o.keep_occlusion = keep_occlusion;
    o.color_space = opt_str(colorspace);
    o.progress = false;
    py::gil_scoped_release release;
    set_exr_threads(omp_get_max_threads());
    reconstruct_albedo(*t.forward_map(), maps, output, o);
}

void bind_images(py::module_& m) {
    m.def("color", &color, py::arg("wavelengths_nm"), py::arg("reflectance"), py::arg("illuminant") = "D65",
          py::arg("observer") = "2",
          "Colour of reflectance spectra (N, W) sampled at wavelengths_nm (W,), as `skinspace color`:\n"
          "dict of (N, 3) 'xyz' (Y = 1 for a perfect reflector), 'lab' (white of the illuminant),\n"
          "'rgb_linear' (linear Rec.709, D65 matrix, no chromatic adaptation). CIE 5 nm rule, 380-780 nm.");
    m.def("mlp_arrays", &mlp_arrays, py::arg("path") = py::none(), py::arg("table") = py::none(),
          "The arrays of an MLP weights file (default: the shipped lut/default_mlp.bin), by name;\n"
          "with `table` (a Table), weights trained on another table are refused.");
}

}  // namespace skinspace::python
