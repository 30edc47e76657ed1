#pragma once
// Training of the skin MLP (skin_mlp.h) on a baked table. (Its use as an inverse method:
// inverse/mlp_invert.h.)
//
// Data: `samples` tones drawn uniform in the warped coordinates, a share `typical_fraction`
// inside the typical-skin box (physics/skin_params.h, MODEL.md; the table's skin prior box when
// the model it was baked from has one, config/skin_prior.h) and the rest over the table's whole box,
// evaluated through the ForwardMap (interpolated colour and spectrum, so off-grid); the
// spectrum is projected on the table's PCA basis (least squares) for the decoder's targets.
// The prior that splits melanin from occlusion is this sampling distribution: the encoder is
// trained on it, so ambiguous colours go to the parameters it makes likely (typical skin).
//
// Stage 1, decoder: u -> (ln rgb, PCA coefficients), loss mlp_loss.h decoder_loss with rows
// weighted so the loss is color_weight * (ln rgb error)^2 + the mean squared ln R error.
// Stage 2, encoder (decoder frozen): every epoch draws a fresh occlusion o ~ U[min_occlusion, 1]
// per sample (rgb * o, target ln o) and fresh smoothness directions; loss mlp_loss.h
// encoder_loss (supervision + cycle + smoothness).
// Adam, minibatches of `batch` in a shuffled order, learning rate on a cosine from
// learning_rate down to 2 % of it over each stage.
//
// Determinism: every random draw comes from mc::Rng streams keyed by (seed, purpose, epoch);
// the products are single-threaded Eigen and the minibatch partition is fixed, so the same
// options and table give bitwise-identical weights (the data evaluation uses the forward
// map's OpenMP batch, which is per item and independent of the thread count).
// Throws std::invalid_argument for bad options (message names the option, value and range).
#include <cstdint>
#include <string>
#include <vector>

#include "forward/forward_map.h"
#include "mlp/skin_mlp.h"

namespace skinspace {

struct MlpTrainOptions {
    uint64_t seed = 1;
    std::vector<int> encoder_hidden = {48, 48};
    std::vector<int> decoder_hidden = {64, 64};
    size_t samples = 300000;        // training tones
    double typical_fraction = 0.8;  // share of the tones inside the typical-skin box
    int decoder_epochs = 120;
    int encoder_epochs = 120;
    int batch = 256;
    double learning_rate = 3e-3;
    double min_occlusion = 0.3;     // augmentation o ~ U[min_occlusion, 1]
    double box_min_occlusion = 0.1; // the encoder's occlusion range [box_min_occlusion, 1]
    double box_margin = 0.05;       // sigmoid box = table box widened by this share of each span
    double color_weight = 30;       // decoder: weight of (ln rgb error)^2 against the ln R MSE
    EncoderLossWeights loss;
    bool progress = false;          // a line per epoch on stderr

    std::string describe() const;   // "key = value" lines (recorded in the weights file)
};

struct MlpTrainReport {
    double seconds = 0, data_seconds = 0;
    double decoder_loss = 0;       // last epoch, mean over batches
    EncoderLossParts encoder_loss; // last epoch, mean over batches
};

// Throws std::invalid_argument naming the first option outside its range (train_skin_mlp
// calls it first; the CLI calls it before loading the table, as a usage error).
void validate_mlp_train_options(const MlpTrainOptions& options);

SkinMlp train_skin_mlp(const ForwardMap& forward, const MlpTrainOptions& options, MlpTrainReport* report = nullptr);

}  // namespace skinspace
