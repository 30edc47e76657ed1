#pragma once
// skinspace.Table: a baked table with its forward map and, made on first use and kept, one
// inverter per (method, options), so that repeated calls (and the image functions) pay the
// table, cache and posterior lattice once. Thread-safety: methods may be called from several
// Python threads (the GIL is released during work; the inverter map is locked).
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <tuple>

#include "core/paths.h"
#include "inverse/inverter.h"
#include "inverse/maps_csv.h"
#include "table/table_info.h"
#include "py_common.h"

namespace skinspace::python {

std::vector<double> occlusion_of(const py::object& occlusion, size_t n);
std::vector<SkinParams> params_of(const FloatArray& p);

class Table {
public:
    explicit Table(const py::object& path) {
        m_path = path.is_none() ? default_table_path() : py::str(path).cast<std::string>();
        py::gil_scoped_release release;
        m_forward = std::make_shared<const ForwardMap>(load_map_table(m_path));
    }

    const std::string& path() const { return m_path; }
    py::array_t<double> wavelengths_nm() const {
        const auto& w = m_forward->table().wavelengths_nm;
        auto out = new_array<double>(w.size());
        std::copy(w.begin(), w.end(), out.mutable_data());
        return out;
    }
    std::string info_json() const {
        py::gil_scoped_release release;
        return table_info_json(inspect_table(m_path));
    }

    py::dict forward(const FloatArray& params, const py::object& occlusion) const;
    py::array_t<float> spectrum(const FloatArray& params, const py::object& occlusion) const;
    py::dict invert(const FloatArray& rgb, const std::string& method, const std::string& refine,
                    std::optional<double> unoccluded_prior, const py::object& mlp) const;
    // The setup of a call's method and options on this table.
    InverterSetup setup(const std::string& method, const std::string& refine, std::optional<double> unoccluded_prior,
                        const py::object& mlp) const;
    // One inverter per (method, refine, prior, weights), made on first use and shared.
    const Inverter& inverter(const InverterSetup& setup) const;

    const std::shared_ptr<const ForwardMap>& forward_map() const { return m_forward; }

private:
    std::string m_path;
    std::shared_ptr<const ForwardMap> m_forward;
    mutable std::mutex m_mutex;
    mutable std::map<std::tuple<int, int, double, std::string>, std::unique_ptr<Inverter>> m_inverters;
};

// Image-level calls (py_images.cpp).
py::dict table_invert_image(const Table& t, const std::string& input, const std::string& output,
                            const std::string& method, const py::object& colorspace, const py::object& mask,
                            const std::string& refine, std::optional<double> unoccluded_prior);
void table_reconstruct(const Table& t, const std::string& maps, const std::string& output, const py::object& bands,
                       const py::object& illuminants, bool keep_occlusion, const py::object& colorspace);

}  // namespace skinspace::python
