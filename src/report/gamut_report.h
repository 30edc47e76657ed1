#pragma once
// Gamut report: where the table's colours lie in CIELAB (D65, CIE 1931 2-degree) and how much
// of each measured set they cover.
//
// Table colours ("the cloud"): the ForwardMap colour at every node and at `refine - 1` evenly
// spaced points between neighbouring nodes along every axis, in the warped coordinates (refine
// = 2: nodes and cell midpoints, ~2^5 = 32 x the node count). Sampling the interpolated map,
// not only the nodes, matters: on lut/default.h5 neighbouring melanin nodes lie 2.65 dE*ab
// apart on average (6.2 at most), so the nodes alone leave holes in 1-unit voxels.
//
// Coverage, two numbers per measured set:
//   * inside the table gamut: the colour's voxel is occupied. The gamut boundary is an
//     occupancy grid in CIELAB (cubic voxels of voxel_de_ab units; a voxel is occupied when a
//     cloud colour falls in it), followed by a morphological closing (dilate, then erode) with
//     a cube of half-width closing_voxels, which fills holes up to that size between samples
//     but keeps the boundary where it is. Why not a convex hull: the skin gamut is not convex
//     (in the L*-b* plane its dark end is a narrow tongue beside empty regions), and a hull
//     would count colours in those concavities as covered.
//     Measured on lut/default.h5 with both ../shared measured sets (Vrhel 26, HySpex 69):
//     nodes only 29,284 (dE*ab)^3, inside 88.5 % / 78.3 %; nodes + closing 40,577, 92.3 % /
//     92.8 %; refine 2 43,782, 96.2 % / 100 %; refine 2 + closing (default) 44,833, 96.2 % /
//     100 %. With refine 2 the closing changes the volume by 2.4 % and no decision.
//   * within dE00 1 of a table colour: the smallest CIEDE2000 difference to a cloud colour is
//     below near_de00. Found among the `knn` nearest cloud colours in dE*ab (exact FLANN kNN);
//     since those need not contain the dE00-nearest one, the reported nearest_de00 is an upper
//     bound of the true minimum and the share a lower bound. The gap is negligible near the
//     gamut, where the cloud is dense (default table: 5.3 M colours in ~45,000 (dE*ab)^3, so
//     on average the 32 nearest lie within ~0.4 dE*ab), and
//     grows far outside it: for a saturated blue ~28 dE00 away, the refine = 2 cloud gave 1
//     dE00 more than the nodes alone (tests/report/report_case_test.cpp). Far colours are not
//     covered either way.
// ITA (individual typology angle, Chardon, Cretois, Hourseau, Int. J. Cosmet. Sci. 13:191-208,
// 1991): ITA = atan2(L* - 50, b*) in degrees (= arctan((L* - 50) / b*) for b* > 0). The
// histogram uses 5-degree bins over [-90, 90]; the category limits of Del Bino & Bernerd
// (Br. J. Dermatol. 169 Suppl. 3:33-40, 2013, doi:10.1111/bjd.12529) are listed for the plot:
// > 55 very light, 41-55 light, 28-41 intermediate, 10-28 tan, -30-10 brown, < -30 dark.
//
// JSON (one object, written by the CLI to report.json): "kind": "gamut", "table" {path, nodes,
// samples, refine, voxel_de_ab, closing_voxels, volume_de_ab3, lab_min, lab_max,
// density_lb / density_ab {x_edges, y_edges, counts[x][y]}, ita {edges, fraction}}, "sets"
// [{label, path, count, names, lab[[L,a,b]], ita_deg, inside, nearest_de00, count_inside,
// count_near, coverage_inside, coverage_near, nearest_de00_median, nearest_de00_max,
// ita_counts, ita_fraction, notes}], "settings". Every number a figure shows is in there.
//
// Thread-safety: a free function (OpenMP inside). Throws what ColorMatcher throws.
#include <vector>

#include <nlohmann/json.hpp>

#include "report/report_inputs.h"

namespace skinspace {

struct GamutOptions {
    int refine = 2;            // cloud samples per cell edge (1 = nodes only)
    double voxel_de_ab = 1.0;  // occupancy voxel edge, CIELAB units
    int closing_voxels = 1;    // closing radius in voxels (0 = no closing)
    int knn = 32;              // dE*ab neighbours examined for the nearest dE00
    double near_de00 = 1.0;    // "within dE00 1 of a table colour"
    double hist_bin_lab = 1.0; // density histogram bin edge, CIELAB units
};

nlohmann::json gamut_report(const ReportTable& table, const std::vector<MeasuredSet>& sets,
                            const GamutOptions& options = {});

// ITA in degrees of a CIELAB colour (see above).
double ita_deg(const Eigen::Vector3d& lab);

// The cloud's CIELAB colours (n x 3 floats, row-major), as described above.
std::vector<float> table_lab_cloud(const ForwardMap& forward, int refine);

}  // namespace skinspace
