#pragma once
// One finished unit of bake work: the reflectance and its standard error at every node for one
// wavelength. Checkpoints make a long bake resumable (kill -9, rerun: finished wavelengths are
// read back, the rest recomputed) and are also the records a shard hands to `skinspace merge`.
//
// Binary layout (little-endian host): magic "SKSPWL01", identity hash of the bake config,
// wavelength index and value, node count, cost tallies, R[N] float32, stderr[N] float32, then
// an FNV-1a 64 checksum of everything before it. A record that is torn, corrupt, or made under
// another config is rejected (read returns false / throws with the reason), never used.
// Thread-safety: free functions; distinct files may be written concurrently.
#include <cstdint>
#include <string>
#include <vector>

namespace skinspace {

struct WavelengthRecord {
    uint64_t identity = 0;     // BakeConfig::identity_hash()
    uint32_t index = 0;        // into the bake's wavelength list
    double wavelength_nm = 0;
    uint64_t walks_capped = 0;
    double cap_bias_bound = 0;  // absolute bias bound of R from the safety cap
    uint64_t scatter_events = 0;
    double wall_time_s = 0;
    std::vector<float> reflectance;  // N
    std::vector<float> stderr_;      // N
};

std::string serialize_record(const WavelengthRecord& r);
// Parses one record at data[pos...]; advances pos. Throws std::runtime_error with the reason.
WavelengthRecord parse_record(const std::string& data, size_t& pos, const std::string& where);

// Checkpoint files: one record per file, written atomically.
void write_checkpoint(const std::string& path, const WavelengthRecord& r);
// False when the file is missing, torn, corrupt, or of another identity/node count (the reason
// goes to *why when given); true and fills r otherwise.
bool read_checkpoint(const std::string& path, uint64_t identity, size_t nodes, WavelengthRecord& r,
                     std::string* why = nullptr);

}  // namespace skinspace
