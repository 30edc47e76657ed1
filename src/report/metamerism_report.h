#pragma once
// Illuminant-metamerism report: how colours that match under D65 hold up under other lights.
//
// Illuminants: reference D65; test A, FL2, FL7, FL11, LED-B1..LED-B5 (config/data, CIE 15:2018
// tables; color/illuminant.h). Observer CIE 1931 2-degree. Every CIELAB is relative to the white
// of its own illuminant (no chromatic adaptation transform: the CIELAB von-Kries-like white
// normalisation is the adaptation, as in the CIE metamerism index).
//
// Part 1, per measured set: each measured spectrum m against its recovered spectrum o * R(p)
// (report_inputs.h). Under every illuminant: dE00 (plain difference) and, under the test ones,
// the special metamerism index M_t (spectral_metrics.h: multiplicative correction by the D65
// tristimulus ratio, then dE00). Under D65 the plain dE00 is the inverse's fit residual.
//
// Part 2, the table: pairs of table nodes whose colours match under D65 (dE00 <= match_de00),
// candidates being each node's pair_knn nearest nodes in D65 CIELAB (exact kNN in dE*ab, so the
// pairs found are a subset of all matching pairs), node spectra from the table (PCA
// reconstruction). For every pair: M_t per test illuminant. Reported: the number of pairs, the
// distribution of M_t per illuminant (quantiles and a histogram), and the top_pairs pairs of
// largest max_t M_t, chosen greedily so that no node appears twice, with their parameters and
// spectra; and the same list among pairs whose two nodes both lie in typical skin (the
// FitPrior box of inverse/refine.h, MODEL.md), since the largest separations overall come from
// the corners of the ranges (oxygenation 0, thickness 10 um).
//
// JSON: "kind": "metamerism", "reference", "illuminants" (test names), "table" {path, nodes,
// wavelength_nm}, "sets" [{label, path, count, names, de00 {ILL: [per spectrum]},
// index {ILL: [...]}, summary {ILL: {de00 {median, p95, max}, index {...}}}}],
// "pairs" {match_de00, pair_knn, count, index_summary {ILL: {median, p95, max}},
// index_hist {edges, counts {ILL: [...]}}, top [{nodes, params [2][5], de00_reference,
// index {ILL}, de00 {ILL}, max_index, spectra [2][W]}], top_typical [same], typical_min,
// typical_max}.
//
// Thread-safety: free function (OpenMP inside). Throws std::invalid_argument for an unknown
// illuminant (listing the valid ones) and what the inputs throw.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "inverse/refine.h"
#include "report/report_inputs.h"

namespace skinspace {

struct MetamerismOptions {
    std::string reference = "D65";
    std::vector<std::string> test_illuminants = {"A",      "FL2",    "FL7",    "FL11",   "LED-B1",
                                                 "LED-B2", "LED-B3", "LED-B4", "LED-B5"};
    double match_de00 = 0.5;  // table pairs "match under the reference"
    int pair_knn = 8;         // candidate partners per node
    size_t top_pairs = 6;
    size_t block_nodes = 8192;
    int hist_bins = 40;
};

// inverse may be null when `sets` is empty (table pairs only).
nlohmann::json metamerism_report(const ReportTable& table, const InverseMap* inverse,
                                 const std::vector<MeasuredSet>& sets, const MetamerismOptions& options = {});

}  // namespace skinspace
