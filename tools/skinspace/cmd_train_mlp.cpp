// skinspace train-mlp: train the compact encoder / decoder pair on a baked table.
#include <cstdio>
#include <memory>

#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "core/paths.h"
#include "inverse/maps_csv.h"
#include "mlp/train_mlp.h"

namespace skinspace::cli {

void add_train_mlp_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "train-mlp",
        "Train the compact MLP (encoder RGB -> 5 parameters + occlusion, decoder parameters -> spectrum) on a "
        "baked table: Eigen, hand-written backpropagation, Adam, deterministic for a seed. Architecture, losses and "
        "measured accuracy: lut/README.md. Use the weights with `skinspace invert --method mlp`.");
    struct Opts {
        std::string table, output;
        MlpTrainOptions train;
        bool quiet = false;
    };
    auto o = std::make_shared<Opts>();
    MlpTrainOptions& t = o->train;
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("-o,--output", o->output, "weights file (default <table stem>_mlp.bin; written atomically)");
    cmd->add_option("--seed", t.seed, "random seed (default 1): same seed, table and options -> identical weights");
    cmd->add_option("--samples", t.samples, "training tones (default 300000)");
    cmd->add_option("--typical-fraction", t.typical_fraction, "share of the tones in the typical-skin box (default 0.8)");
    cmd->add_option("--encoder-hidden", t.encoder_hidden, "encoder hidden layer sizes (default 48 48)")->expected(1, 8);
    cmd->add_option("--decoder-hidden", t.decoder_hidden, "decoder hidden layer sizes (default 64 64)")->expected(1, 8);
    cmd->add_option("--decoder-epochs", t.decoder_epochs, "decoder epochs (default 120)");
    cmd->add_option("--encoder-epochs", t.encoder_epochs, "encoder epochs (default 120)");
    cmd->add_option("--batch", t.batch, "minibatch size (default 256)");
    cmd->add_option("--learning-rate", t.learning_rate, "Adam learning rate at the start of each stage (default 3e-3)");
    cmd->add_option("--min-occlusion", t.min_occlusion, "occlusion augmentation o ~ U[min, 1] (default 0.3)");
    cmd->add_option("--color-weight", t.color_weight, "decoder: weight of the ln rgb error against the ln R MSE (default 30)");
    cmd->add_option("--w-param", t.loss.param, "encoder: weight of the parameter supervision (default 1)");
    cmd->add_option("--w-cycle", t.loss.cycle, "encoder: weight of the cycle loss in ln rgb (default 100)");
    cmd->add_option("--w-smooth", t.loss.smooth, "encoder: weight of the Jacobian (smoothness) penalty (default 1e-3)");
    cmd->add_option("--smooth-step", t.loss.smooth_step, "encoder: finite-difference step of the penalty (default 0.02)");
    cmd->add_flag("-q,--quiet", o->quiet, "no progress on stderr");
    cmd->callback([o]() {
        const std::string table_path = o->table.empty() ? default_table_path() : o->table;
        const std::string out = o->output.empty() ? mlp_path_for(table_path) : o->output;
        refuse_output_over_inputs({out}, {table_path});
        o->train.progress = !o->quiet;
        usage_checked([&] { validate_mlp_train_options(o->train); });  // before the table loads
        check_output_folder(out);  // before the training
        const ForwardMap forward(load_map_table(o->table));
        MlpTrainReport rep;
        const SkinMlp mlp = train_skin_mlp(forward, o->train, &rep);
        mlp.save(out);
        if (!o->quiet)
            std::fprintf(stderr,
                         "skinspace: trained MLP in %.1f s (data %.1f s); decoder loss %.4g, encoder loss param %.4g "
                         "cycle %.4g smooth %.4g; wrote %s\n",
                         rep.seconds, rep.data_seconds, rep.decoder_loss, rep.encoder_loss.param, rep.encoder_loss.cycle,
                         rep.encoder_loss.smooth, out.c_str());
    });
}

}  // namespace skinspace::cli
