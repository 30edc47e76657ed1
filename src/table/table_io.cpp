#include "table/table_io.h"
#include "core/input_limits.h"

#include <H5Cpp.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/format.h"
#include "core/huge_pages.h"
#include "table/table_identity.h"

namespace skinspace {
namespace {

std::mutex g_hdf5_mutex;

template <class T> H5::PredType h5type();
template <> H5::PredType h5type<float>() { return H5::PredType::NATIVE_FLOAT; }
template <> H5::PredType h5type<double>() { return H5::PredType::NATIVE_DOUBLE; }
template <> H5::PredType h5type<uint8_t>() { return H5::PredType::NATIVE_UINT8; }

void put_string_attr(H5::H5Object& obj, const std::string& name, const std::string& value) {
    H5::StrType t(H5::PredType::C_S1, value.empty() ? 1 : value.size());
    H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
    a.write(t, value.empty() ? std::string(" ").substr(0, 0) + '\0' : value);
}

std::string get_string_attr(const H5::H5Object& obj, const std::string& name) {
    H5::Attribute a = obj.openAttribute(name);
    H5::StrType t = a.getStrType();
    std::string v;
    a.read(t, v);
    return v;
}

template <class T> void put_num_attr(H5::H5Object& obj, const std::string& name, T v) {
    H5::Attribute a = obj.createAttribute(name, h5type<T>(), H5::DataSpace(H5S_SCALAR));
    a.write(h5type<T>(), &v);
}
void put_u64_attr(H5::H5Object& obj, const std::string& name, uint64_t v) {
    H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_UINT64, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_UINT64, &v);
}
uint64_t get_u64_attr(const H5::H5Object& obj, const std::string& name) {
    uint64_t v = 0;
    obj.openAttribute(name).read(H5::PredType::NATIVE_UINT64, &v);
    return v;
}
double get_double_attr(const H5::H5Object& obj, const std::string& name) {
    double v = 0;
    obj.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
}

template <class T>
void write_dataset(H5::Group& g, const std::string& name, const std::vector<T>& data,
                   std::vector<hsize_t> dims, bool compress) {
    H5::DataSpace space(int(dims.size()), dims.data());
    H5::DSetCreatPropList plist;
    if (compress && !data.empty()) {
        std::vector<hsize_t> chunk = dims;
        // Chunks of ~1 MiB rows keep random access cheap and compression effective.
        hsize_t row = 1;
        for (size_t i = 1; i < dims.size(); ++i) row *= dims[i];
        chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], (1 << 20) / (row * sizeof(T)) + 1));
        plist.setChunk(int(chunk.size()), chunk.data());
        plist.setShuffle();
        plist.setDeflate(6);
    }
    H5::DataSet ds = g.createDataSet(name, h5type<T>(), space, plist);
    if (!data.empty()) ds.write(data.data(), h5type<T>());
    put_string_attr(ds, "fnv1a64", hex64(fnv1a64(data.data(), data.size() * sizeof(T))));
    // Closing writes the chunk cache; the destructor would only print a failure (full disk)
    // and carry on, so close here, where a failure throws.
    ds.close();
}

template <class T>
std::vector<T> read_dataset(const H5::Group& g, const std::string& name, size_t expect,
                            const std::string& path) {
    H5::DataSet ds;
    try {
        ds = g.openDataSet(name);
    } catch (const H5::Exception&) {
        throw std::runtime_error(path + ": dataset '" + name + "' is missing (not a complete skinspace table?)");
    }
    H5::DataSpace space = ds.getSpace();
    hssize_t n = space.getSimpleExtentNpoints();
    std::vector<T> v;
    if (size_t(n) != expect)
        throw std::runtime_error(path + ": dataset '" + name + "' has " + std::to_string(n) +
                                 " values, the grid needs " + std::to_string(expect));
    try {
        // A corrupted layout message can claim less raw storage than the shape needs, and
        // HDF5 1.10 then copies past its own buffer (found by ASan on bit-flipped tables).
        // Uncompressed datasets must hold exactly their bytes; refuse anything else unread.
        H5D_layout_t layout = ds.getCreatePlist().getLayout();
        if ((layout == H5D_CONTIGUOUS || layout == H5D_COMPACT) && expect &&
            ds.getStorageSize() != hsize_t(expect * sizeof(T)))
            throw std::runtime_error(path + ": dataset '" + name + "' stores " +
                                     std::to_string(ds.getStorageSize()) + " bytes, its shape needs " +
                                     std::to_string(expect * sizeof(T)) +
                                     ": the file is damaged; re-bake or restore it");
        // A chunked dataset can claim any shape with almost no chunks stored (the rest read
        // as fill values), and the grid it must match is itself read from the file: a 30 KB
        // file made read_table allocate gigabytes (tests/fuzz table_loader). deflate never
        // compresses more than 1032:1, so a real table stores at least 1/1032 of its bytes.
        constexpr hsize_t kMaxDeflateRatio = 1032;
        if (layout == H5D_CHUNKED && expect &&
            ds.getStorageSize() * kMaxDeflateRatio < hsize_t(expect * sizeof(T)))
            throw std::runtime_error(path + ": dataset '" + name + "' stores " +
                                     std::to_string(ds.getStorageSize()) + " bytes, too few for the " +
                                     std::to_string(expect * sizeof(T)) +
                                     " its shape needs even compressed: the file is damaged; re-bake or restore it");
        if (ds.getDataType().getSize() != sizeof(T))
            throw std::runtime_error(path + ": dataset '" + name + "' has elements of " +
                                     std::to_string(ds.getDataType().getSize()) + " bytes, expected " +
                                     std::to_string(sizeof(T)) + ": the file is damaged or not a skinspace table");
        resize_on_huge_pages(v, expect);  // the node colours: 2.6 MB each for lut/default.h5
        if (expect) ds.read(v.data(), h5type<T>());
    } catch (const H5::Exception& e) {
        throw std::runtime_error(path + ": dataset '" + name + "' cannot be read (" +
                                 e.getDetailMsg() + "): the file is damaged; re-bake or restore it");
    }
    std::string want = get_string_attr(ds, "fnv1a64");
    std::string got = hex64(fnv1a64(v.data(), v.size() * sizeof(T)));
    if (want != got)
        throw std::runtime_error(path + ": checksum mismatch in dataset '" + name + "' (stored " + want +
                                 ", computed " + got + "): the file is corrupt; re-bake or restore it");
    return v;
}

// Provenance attributes, in a fixed order, covered by one checksum.
std::string attributes_digest_text(const SkinTable& t) {
    const TableProvenance& p = t.provenance;
    return p.model_toml + '\x1f' + p.bake_toml + '\x1f' + std::to_string(p.seed) + '\x1f' +
           std::to_string(p.walks_per_wavelength) + '\x1f' + p.code_version + '\x1f' + p.created_utc +
           '\x1f' + std::to_string(p.wall_time_s) + '\x1f' + p.boundary + '\x1f' + p.bias_bound + '\x1f' +
           std::to_string(p.walks_capped) + '\x1f' + std::to_string(t.pca_components) + '\x1f' +
           std::to_string(p.pca_rms_error) + '\x1f' + std::to_string(p.pca_max_abs_error);
}

void write_h5_contents(H5::H5File& f, const SkinTable& t) {
    H5::Group root = f.openGroup("/");
    put_string_attr(root, "format", "skinspace-table");
    put_num_attr<double>(root, "format_version", kTableFormatVersion);
    const TableProvenance& p = t.provenance;
    put_string_attr(root, "model_toml", p.model_toml);
    put_string_attr(root, "bake_toml", p.bake_toml);
    put_u64_attr(root, "seed", p.seed);
    put_u64_attr(root, "walks_per_wavelength", p.walks_per_wavelength);
    put_string_attr(root, "code_version", p.code_version);
    put_string_attr(root, "created_utc", p.created_utc);
    put_num_attr<double>(root, "wall_time_s", p.wall_time_s);
    put_string_attr(root, "boundary", p.boundary);
    put_string_attr(root, "bias_bound", p.bias_bound);
    put_u64_attr(root, "walks_capped", p.walks_capped);
    put_u64_attr(root, "pca_components", uint64_t(t.pca_components));
    put_num_attr<double>(root, "pca_rms_error", p.pca_rms_error);
    put_num_attr<double>(root, "pca_max_abs_error", p.pca_max_abs_error);
    put_string_attr(root, "colour", "XYZ, linear sRGB (Rec.709, D65), CIELAB: D65, CIE 1931 2-degree, Y = 1 for a perfect reflector");
    put_string_attr(root, "attributes_fnv1a64", hex64(fnv1a64(attributes_digest_text(t))));

    size_t N = t.nodes(), W = t.wavelengths();
    H5::Group grid = f.createGroup("/grid");
    for (const Axis& a : t.grid.axes) {
        write_dataset(grid, a.name, a.values(), {hsize_t(a.nodes)}, false);
        H5::DataSet ds = grid.openDataSet(a.name);
        put_string_attr(ds, "warp", warp_name(a.warp));
        put_num_attr<double>(ds, "min", a.min);
        put_num_attr<double>(ds, "max", a.max);
    }
    write_dataset(root, "wavelengths_nm", t.wavelengths_nm, {hsize_t(W)}, false);
    H5::Group spectra = f.createGroup("/spectra");
    if (t.pca_components > 0) {
        size_t C = size_t(t.pca_components);
        write_dataset(spectra, "mean_ln_r", t.mean_ln_r, {hsize_t(W)}, false);
        write_dataset(spectra, "basis", t.basis, {hsize_t(C), hsize_t(W)}, false);
        write_dataset(spectra, "coefficients", t.coefficients, {hsize_t(N), hsize_t(C)}, true);
    } else {
        write_dataset(spectra, "reflectance", t.full_spectra, {hsize_t(N), hsize_t(W)}, true);
    }
    std::vector<uint8_t> codes(t.spectra_stderr.size());
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = encode_stderr(t.spectra_stderr[i]);
    write_dataset(spectra, "stderr_code", codes, {hsize_t(N), hsize_t(codes.empty() ? 0 : W)}, true);
    H5::DataSet sc = spectra.openDataSet("stderr_code");
    put_string_attr(sc, "encoding", "0 = 0; else stderr = 10^(-8 + (code - 1) * 8/254)");
    H5::Group color = f.createGroup("/color");
    write_dataset(color, "xyz", t.xyz, {hsize_t(N), 3}, true);
    write_dataset(color, "rgb_linear", t.rgb_linear, {hsize_t(N), 3}, true);
    write_dataset(color, "lab", t.lab, {hsize_t(N), 3}, true);
}

// Writes the table to `path` in HDF5's 1.8 file format (superblock v2, object headers v2;
// read by HDF5 >= 1.8, h5py, MATLAB), whose metadata blocks all carry checksums: libhdf5 then
// refuses a damaged header before decoding it (the 1.6-era default format has none, and
// libhdf5 1.10.8 decodes a damaged attribute name past its buffer: tests/fuzz/README.md).
// The file is built in memory (core driver) and written to disk in one piece at close:
// with the default driver a full disk failed only inside H5Fclose, which H5File's destructor
// merely prints, leaving a truncated table renamed into place, and the half-closed file then
// crashed libhdf5's atexit cleanup (tests/bake/full_disk_test.cpp, full_disk_cli_test.cpp).
void write_h5(const SkinTable& t, const std::string& path) {
    H5::FileAccPropList fapl;
    fapl.setCore(size_t(1) << 20, true);  // grow in 1 MiB steps; written to `path` at close
    fapl.setLibverBounds(H5F_LIBVER_V18, H5F_LIBVER_V18);
    H5::H5File f(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
    write_h5_contents(f, t);  // its groups are closed on return
    f.close();                // throws when the disk refuses the bytes
}

// rgb_lab false: the node linear sRGB and CIELAB are not read either (read_table_identity only;
// the table is then not given out).
SkinTable read_h5(const std::string& path, const TableReadOptions& opt, bool rgb_lab) {
    H5::H5File f;
    try {
        f.openFile(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception&) {
        throw std::runtime_error(path + ": cannot open as an HDF5 table (missing, unreadable, truncated or not HDF5)");
    }
    H5::Group root = f.openGroup("/");
    SkinTable t;
    try {
        if (get_string_attr(root, "format") != "skinspace-table") throw H5::Exception();
    } catch (const H5::Exception&) {
        throw std::runtime_error(path + ": not a skinspace table (root attribute format != skinspace-table)");
    }
    double version = get_double_attr(root, "format_version");
    if (version != kTableFormatVersion)
        throw std::runtime_error(path + ": table format version " + format_number(version) +
                                 ", this skinspace reads version " + std::to_string(kTableFormatVersion) +
                                 "; re-bake the table with this version");
    TableProvenance& p = t.provenance;
    p.model_toml = get_string_attr(root, "model_toml");
    p.bake_toml = get_string_attr(root, "bake_toml");
    p.seed = get_u64_attr(root, "seed");
    p.walks_per_wavelength = get_u64_attr(root, "walks_per_wavelength");
    p.code_version = get_string_attr(root, "code_version");
    p.created_utc = get_string_attr(root, "created_utc");
    p.wall_time_s = get_double_attr(root, "wall_time_s");
    p.boundary = get_string_attr(root, "boundary");
    p.bias_bound = get_string_attr(root, "bias_bound");
    p.walks_capped = get_u64_attr(root, "walks_capped");
    t.pca_components = int(get_u64_attr(root, "pca_components"));
    p.pca_rms_error = get_double_attr(root, "pca_rms_error");
    p.pca_max_abs_error = get_double_attr(root, "pca_max_abs_error");
    if (get_string_attr(root, "attributes_fnv1a64") != hex64(fnv1a64(attributes_digest_text(t))))
        throw std::runtime_error(path + ": checksum mismatch in the attributes (provenance): the file is corrupt; re-bake or restore it");

    H5::Group grid = f.openGroup("/grid");
    for (int i = 0; i < kParamCount; ++i) {
        Axis& a = t.grid.axes[size_t(i)];
        a.name = kParamNames[size_t(i)];
        H5::DataSet ds = grid.openDataSet(a.name);
        a.nodes = int(ds.getSpace().getSimpleExtentNpoints());
        a.warp = parse_warp(get_string_attr(ds, "warp"));
        a.min = get_double_attr(ds, "min");
        a.max = get_double_attr(ds, "max");
        std::vector<double> v = read_dataset<double>(grid, a.name, size_t(a.nodes), path);
        std::vector<double> expect = a.values();
        for (size_t k = 0; k < v.size(); ++k)
            if (std::abs(v[k] - expect[k]) > 1e-9 * std::max(1.0, std::abs(expect[k])))
                throw std::runtime_error(path + ": grid axis '" + a.name + "' node " + std::to_string(k) +
                                         " does not follow its warp (" + warp_name(a.warp) + ")");
    }
    H5::DataSet wl = root.openDataSet("wavelengths_nm");
    size_t W = size_t(wl.getSpace().getSimpleExtentNpoints());
    t.wavelengths_nm = read_dataset<double>(root, "wavelengths_nm", W, path);
    size_t N = t.nodes();
    if (size_t(t.pca_components) > W)  // also catches a stored count past INT_MAX (negative)
        throw std::runtime_error(path + ": attribute pca_components = " + std::to_string(t.pca_components) +
                                 " exceeds the " + std::to_string(W) +
                                 " wavelengths: the file is damaged or not a skinspace table");
    H5::Group spectra = f.openGroup("/spectra");
    t.spectra_loaded = opt.load_spectra;
    if (!opt.load_spectra) {
        // Skipped unread (skin_table.h: spectrum() then throws).
    } else if (t.pca_components > 0) {
        size_t C = size_t(t.pca_components);
        t.mean_ln_r = read_dataset<float>(spectra, "mean_ln_r", W, path);
        t.basis = read_dataset<float>(spectra, "basis", C * W, path);
        t.coefficients = read_dataset<float>(spectra, "coefficients", N * C, path);
    } else {
        t.full_spectra = read_dataset<float>(spectra, "reflectance", N * W, path);
    }
    if (opt.load_stderr || opt.stderr_code_counts) {
        H5::DataSet sc = spectra.openDataSet("stderr_code");
        size_t n = size_t(sc.getSpace().getSimpleExtentNpoints());
        std::vector<uint8_t> codes = read_dataset<uint8_t>(spectra, "stderr_code", n == 0 ? 0 : N * W, path);
        if (opt.stderr_code_counts) {
            std::array<uint64_t, 256>& counts = *opt.stderr_code_counts;
            counts.fill(0);
            for (uint8_t c : codes) ++counts[c];
        }
        if (opt.load_stderr) {
            t.spectra_stderr.resize(codes.size());
            for (size_t i = 0; i < codes.size(); ++i) t.spectra_stderr[i] = decode_stderr(codes[i]);
        }
    }
    H5::Group color = f.openGroup("/color");
    t.xyz = read_dataset<float>(color, "xyz", N * 3, path);
    if (rgb_lab) {
        t.rgb_linear = read_dataset<float>(color, "rgb_linear", N * 3, path);
        t.lab = read_dataset<float>(color, "lab", N * 3, path);
    }
    return t;
}

}  // namespace

uint8_t encode_stderr(float se) {
    if (!(se > 0)) return 0;
    double c = 1 + std::round((std::log10(double(se)) - kStderrLog10Min) / kStderrLog10Step);
    return uint8_t(std::clamp(c, 1.0, 255.0));
}

float decode_stderr(uint8_t code) {
    if (code == 0) return 0.f;
    return float(std::pow(10.0, kStderrLog10Min + double(code - 1) * kStderrLog10Step));
}

void write_table(const SkinTable& table, const std::string& path) {
    // A table read without its spectra would be written as one with empty spectra.
    table.require_spectra(("write_table '" + path + "'").c_str());
    std::lock_guard<std::mutex> lock(g_hdf5_mutex);
    H5::Exception::dontPrint();
    write_atomically(path, [&](const std::string& tmp) {
        try {
            write_h5(table, tmp);
        } catch (const H5::Exception& e) {
            throw std::runtime_error("cannot write table '" + path + "': HDF5: " + e.getDetailMsg() +
                                     " (is the directory writable, is the disk full? free space or choose another -o)");
        }
    });
}

namespace {

SkinTable read_checked(const std::string& path, const TableReadOptions& options, bool rgb_lab) {
    check_input_file(path, InputKind::table);  // bounded, regular (HDF5 seeks): core/input_limits.h
    std::lock_guard<std::mutex> lock(g_hdf5_mutex);
    H5::Exception::dontPrint();
    try {
        return read_h5(path, options, rgb_lab);
    } catch (const H5::Exception& e) {
        throw std::runtime_error(path + ": damaged or incomplete table (" + e.getDetailMsg() +
                                 "); re-bake or restore it");
    }
}

}  // namespace

SkinTable read_table(const std::string& path, const TableReadOptions& options) {
    return read_checked(path, options, true);
}

uint64_t read_table_identity(const std::string& path) {
    TableReadOptions what;
    what.load_stderr = false;
    what.load_spectra = false;
    return table_identity(read_checked(path, what, false));
}

std::string verify_table(const std::string& path) {
    try {
        // Every dataset, the standard errors counted rather than decoded (the same checksums).
        std::array<uint64_t, 256> counts{};
        TableReadOptions all;
        all.load_stderr = false;
        all.stderr_code_counts = &counts;
        read_table(path, all);
        return "";
    } catch (const std::exception& e) {
        return e.what();
    }
}

}  // namespace skinspace
