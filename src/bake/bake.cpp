#include "bake/bake.h"

#include "core/clock.h"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <cstring>
#include <unistd.h>

#include "color/cielab.h"
#include "color/color_matcher.h"
#include "color/srgb.h"
#include "core/atomic_file.h"
#include "core/checksum.h"
#include "core/output_policy.h"
#include "core/paths.h"
#include "core/progress.h"
#include "mc/white.h"
#include "physics/skin_optics.h"
#include "bake/path_reweight.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

// ln R is compressed; reflectances below this floor (far below any Monte Carlo resolution)
// are clamped so the logarithm stays finite.
constexpr double kLnFloor = 1e-8;


// The epidermal and dermal absorptions of the grid at one wavelength (index order of Grid).
void layer_absorptions(const SkinOptics& optics, const Grid& grid, double l, std::vector<double>& epi,
                       std::vector<double>& derm) {
    auto vm = grid.axes[0].values(), phi = grid.axes[1].values();
    auto vb = grid.axes[2].values(), s = grid.axes[3].values();
    epi.clear();
    derm.clear();
    for (double m : vm)
        for (double p : phi) epi.push_back(optics.mu_a_epidermis_per_cm(m, p, l));
    for (double b : vb)
        for (double o : s) derm.push_back(optics.mu_a_dermis_per_cm(b, o, l));
}

void check_wavelengths(const BakeConfig& c, const SkinOptics& optics) {
    for (double l : c.wavelengths_nm) {
        try {
            optics.check_wavelength(l);
        } catch (const std::invalid_argument& e) {
            throw std::runtime_error(c.model.source_path + ": key 'spectrum': " + e.what() +
                                     "; narrow spectrum.start/stop");
        }
    }
}

void check_writable(const std::string& output) {
    check_output_folder(output);  // through symlinks: a link into a missing folder fails here
    fs::path p(resolve_output(output).path);
    fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (!fs::is_directory(dir))
        throw std::runtime_error("output folder '" + dir.string() + "' does not exist; create it or choose another -o");
    std::string probe = (dir / (".skinspace_write_probe_" + std::to_string(::getpid()))).string();
    std::ofstream f(probe);
    if (!f) throw std::runtime_error("cannot write to '" + dir.string() + "' (permission?); choose another -o");
    f.close();
    fs::remove(probe);
}

std::string shard_file_text(const BakeConfig& c, const std::vector<WavelengthRecord>& recs, int i, int n) {
    std::string s = "SKSPSHRD";
    auto put_str = [&](const std::string& t) {
        uint64_t len = t.size();
        s.append(reinterpret_cast<const char*>(&len), 8);
        s += t;
    };
    put_str(c.source_text);
    put_str(c.model.source_text);
    put_str(c.source_path);
    uint32_t meta[3] = {uint32_t(i), uint32_t(n), uint32_t(recs.size())};
    s.append(reinterpret_cast<const char*>(meta), sizeof meta);
    for (auto& r : recs) s += serialize_record(r);
    uint64_t h = fnv1a64(s);
    s.append(reinterpret_cast<const char*>(&h), 8);
    return s;
}

}  // namespace

WavelengthRecord bake_wavelength(const BakeConfig& c, size_t wi) {
    auto t0 = std::chrono::steady_clock::now();
    SkinOptics optics(c.model);
    double l = c.wavelengths_nm.at(wi);
    std::vector<double> epi, derm;
    layer_absorptions(optics, c.grid, l, epi, derm);
    double mu_a_min = std::min(*std::min_element(epi.begin(), epi.end()),
                               *std::min_element(derm.begin(), derm.end()));
    mc::Medium medium;
    medium.mu_s_per_cm = optics.mu_s_per_cm(l);
    medium.g = optics.g(l);
    medium.n_inside = c.model.refractive_index;
    medium.boundary = c.model.exit == ExitBoundary::Fresnel ? mc::Boundary::Fresnel : mc::Boundary::IndexMatched;
    std::vector<double> thickness_cm;
    for (double t : c.grid.axes[4].values()) thickness_cm.push_back(t * 1e-4);
    // Stream = wavelength in picometres: a wavelength's walks do not depend on which other
    // wavelengths the bake has.
    uint64_t stream = uint64_t(std::llround(l * 1000.0));
    mc::WhiteWalks walks = mc::trace_white(medium, thickness_cm, mu_a_min, c.walks_per_wavelength, c.seed, stream);

    const Grid& g = c.grid;
    WavelengthRecord r;
    r.identity = c.identity_hash();
    r.index = uint32_t(wi);
    r.wavelength_nm = l;
    r.walks_capped = walks.walks_capped;
    r.cap_bias_bound = walks.capped_bound_sum / double(walks.walks_launched);
    r.scatter_events = walks.scatter_events;
    r.reflectance.assign(g.node_count(), 0.f);
    r.stderr_.assign(g.node_count(), 0.f);
    long K = long(g.thickness_count());
#pragma omp parallel for schedule(dynamic, 1)
    for (long k = 0; k < K; ++k) {
        ExitedWalks v;
        v.launched = walks.walks_launched;
        v.weight = walks.weight.data();
        v.path_total_cm = walks.path_total_cm.data();
        v.path_epi_cm = walks.path_epi_cm.data() + k;
        v.stride = size_t(K);
        v.count = walks.reflected_count();
        ReweightResult rr = reweight_grid(v, epi, derm);
        for (size_t i = 0; i < epi.size(); ++i)
            for (size_t j = 0; j < derm.size(); ++j) {
                size_t n = g.node(i, j, size_t(k));
                r.reflectance[n] = float(rr.reflectance(Eigen::Index(i), Eigen::Index(j)));
                r.stderr_[n] = float(rr.stderr_(Eigen::Index(i), Eigen::Index(j)));
            }
    }
    r.wall_time_s = seconds_since(t0);
    return r;
}

SkinTable finalize_table(const BakeConfig& c, const std::vector<WavelengthRecord>& recs) {
    SkinTable t;
    t.grid = c.grid;
    t.wavelengths_nm = c.wavelengths_nm;
    size_t N = c.grid.node_count(), W = c.wavelengths_nm.size();
    if (recs.size() != W) throw std::logic_error("finalize_table: one record per wavelength needed");
    // Node-major spectra (N x W) for colours and PCA.
    Eigen::MatrixXf R(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(W));
    t.spectra_stderr.resize(N * W);
    for (size_t w = 0; w < W; ++w)
        for (size_t n = 0; n < N; ++n) {
            R(Eigen::Index(n), Eigen::Index(w)) = recs[w].reflectance[n];
            t.spectra_stderr[n * W + w] = recs[w].stderr_[n];
        }
    ColorMatcher cm(c.wavelengths_nm, "D65", "2");
    Eigen::MatrixX3d xyz = cm.xyz(Eigen::MatrixXd(R.cast<double>()));
    Eigen::MatrixX3d rgb = xyz_to_linear_srgb_rows(xyz);
    Eigen::MatrixX3d lab = xyz_to_lab_rows(xyz, cm.white_xyz());
    t.xyz.resize(N * 3);
    t.rgb_linear.resize(N * 3);
    t.lab.resize(N * 3);
    for (size_t n = 0; n < N; ++n)
        for (int j = 0; j < 3; ++j) {
            t.xyz[n * 3 + size_t(j)] = float(xyz(Eigen::Index(n), j));
            t.rgb_linear[n * 3 + size_t(j)] = float(rgb(Eigen::Index(n), j));
            t.lab[n * 3 + size_t(j)] = float(lab(Eigen::Index(n), j));
        }
    t.pca_components = c.pca_components;
    if (c.pca_components == 0) {
        t.full_spectra.resize(N * W);
        for (size_t n = 0; n < N; ++n)
            for (size_t w = 0; w < W; ++w) t.full_spectra[n * W + w] = R(Eigen::Index(n), Eigen::Index(w));
    } else {
        // PCA of ln R: covariance accumulated in double over row blocks (deterministic order).
        Eigen::VectorXd mean = Eigen::VectorXd::Zero(Eigen::Index(W));
        Eigen::MatrixXd lnR = R.cast<double>().array().max(kLnFloor).log().matrix();
        mean = lnR.colwise().mean().transpose();
        lnR.rowwise() -= mean.transpose();
        Eigen::MatrixXd cov = (lnR.transpose() * lnR) / double(N);
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
        size_t C = size_t(c.pca_components);
        Eigen::MatrixXd basis(static_cast<Eigen::Index>(C), static_cast<Eigen::Index>(W));  // rows: largest eigenvalues first
        for (size_t k = 0; k < C; ++k) {
            Eigen::VectorXd v = es.eigenvectors().col(Eigen::Index(W - 1 - k));
            // Fix the sign (eigenvectors are defined up to sign): largest |component| positive.
            Eigen::Index imax;
            v.cwiseAbs().maxCoeff(&imax);
            if (v(imax) < 0) v = -v;
            basis.row(Eigen::Index(k)) = v.transpose();
        }
        Eigen::MatrixXd coef = lnR * basis.transpose();  // N x C
        t.mean_ln_r.resize(W);
        t.basis.resize(C * W);
        t.coefficients.resize(N * C);
        for (size_t w = 0; w < W; ++w) t.mean_ln_r[w] = float(mean(Eigen::Index(w)));
        for (size_t k = 0; k < C; ++k)
            for (size_t w = 0; w < W; ++w) t.basis[k * W + w] = float(basis(Eigen::Index(k), Eigen::Index(w)));
        for (size_t n = 0; n < N; ++n)
            for (size_t k = 0; k < C; ++k) t.coefficients[n * C + k] = float(coef(Eigen::Index(n), Eigen::Index(k)));
        // The compression error, as stored (float coefficients), against the full spectra.
        double sq = 0, worst = 0;
        std::vector<float> rec(W);
        for (size_t n = 0; n < N; ++n) {
            t.spectrum(n, rec.data());
            for (size_t w = 0; w < W; ++w) {
                double d = double(rec[w]) - double(R(Eigen::Index(n), Eigen::Index(w)));
                sq += d * d;
                worst = std::max(worst, std::abs(d));
            }
        }
        t.provenance.pca_rms_error = std::sqrt(sq / double(N * W));
        t.provenance.pca_max_abs_error = worst;
    }
    TableProvenance& p = t.provenance;
    p.model_toml = c.model.source_text;
    p.bake_toml = c.source_text;
    p.seed = c.seed;
    p.walks_per_wavelength = c.walks_per_wavelength;
    p.code_version = version_string();
    p.created_utc = utc_now_iso8601();
    p.boundary = exit_boundary_name(c.model.exit);
    double bias = 0, wall = 0;
    for (auto& r : recs) {
        bias = std::max(bias, r.cap_bias_bound);
        wall += r.wall_time_s;
        p.walks_capped += r.walks_capped;
    }
    p.wall_time_s = wall;
    std::ostringstream b;
    b.precision(3);
    b << "white Monte Carlo with Russian roulette on the least-absorbing tone (unbiased); safety cap "
         "dropped " << p.walks_capped << " walks in total, absolute bias of any R <= " << bias;
    p.bias_bound = b.str();
    return t;
}

std::vector<WavelengthRecord> bake_shard_records(const BakeConfig& c, const BakeOptions& o, BakeSummary& s) {
    if (o.output.empty()) throw std::invalid_argument("bake: no output path (-o)");
    if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
        throw std::invalid_argument("bake: shard " + std::to_string(o.shard_index) + "/" +
                                    std::to_string(o.shard_count) + " is invalid: use i/N with 0 <= i < N");
    SkinOptics optics(c.model);
    check_wavelengths(c, optics);
    check_writable(o.output);

    std::string ckpt_dir = o.output + ".ckpt";
    fs::create_directories(ckpt_dir);
    size_t W = c.wavelengths_nm.size(), N = c.grid.node_count();
    std::vector<size_t> mine;
    for (size_t w = 0; w < W; ++w)
        if (int(w % size_t(o.shard_count)) == o.shard_index) mine.push_back(w);

    std::vector<WavelengthRecord> recs(mine.size());
    Progress progress("bake", long(mine.size()), "wavelengths", o.progress);
    for (size_t i = 0; i < mine.size(); ++i) {
        size_t w = mine[i];
        std::string ck = ckpt_dir + "/w" + std::to_string(w) + ".bin";
        if (read_checkpoint(ck, c.identity_hash(), N, recs[i])) {
            ++s.wavelengths_resumed;
        } else {
            recs[i] = bake_wavelength(c, w);
            write_checkpoint(ck, recs[i]);
            ++s.wavelengths_computed;
        }
        s.scatter_events += recs[i].scatter_events;
        progress.advance();
    }
    progress.finish();
    return recs;
}

void write_baked_table(const BakeConfig& c, const BakeOptions& o, const std::vector<WavelengthRecord>& recs) {
    write_table(finalize_table(c, recs), o.output);
    if (!o.keep_checkpoints) fs::remove_all(o.output + ".ckpt");
}

BakeSummary run_bake(const BakeConfig& c, const BakeOptions& o) {
    auto t0 = std::chrono::steady_clock::now();
    BakeSummary s;
    std::vector<WavelengthRecord> recs = bake_shard_records(c, o, s);
    if (o.shard_count == 1) {
        write_baked_table(c, o, recs);
    } else {
        write_file_atomically(o.output, shard_file_text(c, recs, o.shard_index, o.shard_count));
        if (!o.keep_checkpoints) fs::remove_all(o.output + ".ckpt");
    }
    s.wall_time_s = seconds_since(t0);
    return s;
}

void merge_shards(const std::vector<std::string>& paths, const std::string& output, bool progress) {
    if (paths.empty()) throw std::invalid_argument("merge: no shard files given");
    check_writable(output);
    std::string bake_text, model_text, bake_name;
    std::vector<WavelengthRecord> all;
    int count = -1;
    std::vector<int> seen_shards;
    for (auto& path : paths) {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw std::runtime_error(path + ": cannot open shard file");
        std::ostringstream ss;
        ss << f.rdbuf();
        std::string s = ss.str();
        if (s.size() < 16 || s.compare(0, 8, "SKSPSHRD") != 0)
            throw std::runtime_error(path + ": not a skinspace shard file (made by bake --shard i/N)");
        uint64_t stored;
        std::memcpy(&stored, s.data() + s.size() - 8, 8);
        if (fnv1a64(s.data(), s.size() - 8) != stored)
            throw std::runtime_error(path + ": shard file checksum mismatch (corrupt or truncated); re-run that shard");
        size_t pos = 8;
        auto get_str = [&]() {
            uint64_t len;
            std::memcpy(&len, s.data() + pos, 8);
            pos += 8;
            std::string t = s.substr(pos, len);
            pos += len;
            return t;
        };
        std::string bt = get_str(), mt = get_str(), bn = get_str();
        uint32_t meta[3];
        std::memcpy(meta, s.data() + pos, sizeof meta);
        pos += sizeof meta;
        if (bake_text.empty()) {
            bake_text = bt;
            model_text = mt;
            bake_name = bn;
            count = int(meta[1]);
        } else if (bt != bake_text || mt != model_text || int(meta[1]) != count) {
            throw std::runtime_error(path + ": shard of a different bake (config or shard count differs from " + paths[0] + ")");
        }
        seen_shards.push_back(int(meta[0]));
        for (uint32_t i = 0; i < meta[2]; ++i) all.push_back(parse_record(s, pos, path));
    }
    // Rebuild the config from the embedded text (relative paths resolve against the original
    // config's folder, as during the bake).
    auto dir = fs::path(bake_name).parent_path();
    BakeConfig c = parse_bake_config(bake_text, bake_name, dir.empty() ? "." : dir.string());
    if (c.model.source_text != model_text)
        throw std::runtime_error("merge: the model config at '" + c.model.source_path +
                                 "' changed since the shards were baked; restore it or re-bake");
    size_t W = c.wavelengths_nm.size();
    std::vector<WavelengthRecord> recs(W);
    std::vector<int> have(W, 0);
    for (auto& r : all) {
        if (r.index >= W || r.identity != c.identity_hash())
            throw std::runtime_error("merge: a record does not belong to this bake");
        if (have[r.index]++) throw std::runtime_error("merge: wavelength " + std::to_string(r.wavelength_nm) + " nm appears in two shards");
        recs[r.index] = std::move(r);
    }
    for (size_t w = 0; w < W; ++w)
        if (!have[w])
            throw std::runtime_error("merge: wavelength " + std::to_string(c.wavelengths_nm[w]) + " nm (shard " +
                                     std::to_string(w % size_t(count)) + "/" + std::to_string(count) +
                                     ") is missing: pass every shard file");
    if (progress) std::fprintf(stderr, "merge: %zu shards, %zu wavelengths complete; finalising\n", paths.size(), W);
    write_table(finalize_table(c, recs), output);
}

}  // namespace skinspace
