// pwclo_train: train PWCLO-Net on sequences in KITTI layout (real KITTI or pwclo_synth output).
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/error.h"
#include "tools/net/augmentation_flags.h"
#include "tools/tool_main.h"

namespace {

// SIGINT / SIGTERM: the first asks the trainer to stop after the current step and write what it
// writes at the end; a second one ends the process at once.
std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int sig) {
  if (g_stop.exchange(true)) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  const char msg[] =
      "\npwclo_train: stopping after this step (validation, checkpoint, final model); again to quit at once\n";
  (void)!write(2, msg, sizeof msg - 1);
}
void installStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

/// --nproc N on one machine: this process is rank 0; ranks 1..N-1 are this program again with
/// RANK / WORLD_SIZE / PWCLO_DIST_FILE in their environment.
std::vector<pid_t> spawnRanks(int nproc, const std::string& rendezvous, char** argv) {
  std::vector<pid_t> children;
  for (int r = 1; r < nproc; ++r) {
    const pid_t pid = fork();
    if (pid < 0) throw pcl_pwclo::Error("--nproc: fork failed");
    if (pid == 0) {
      setenv("RANK", std::to_string(r).c_str(), 1);
      setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
      setenv("PWCLO_DIST_FILE", rendezvous.c_str(), 1);
      setenv("PWCLO_TRAIN_CHILD", "1", 1);
      execv("/proc/self/exe", argv);
      std::perror("pwclo_train: exec");
      _exit(127);
    }
    children.push_back(pid);
  }
  setenv("RANK", "0", 1);
  setenv("WORLD_SIZE", std::to_string(nproc).c_str(), 1);
  setenv("PWCLO_DIST_FILE", rendezvous.c_str(), 1);
  return children;
}

constexpr const char* kDescription =
    "pwclo_train - train PWCLO-Net (Wang et al., CVPR 2021) on KITTI-layout sequences.\n\n"
    "Pairs (j-1, j) of the training sequences (PC1 = scan j, PC2 = scan j-1, plus the identity pair\n"
    "of frame 0), preprocessed as the paper (crop 60 m x 60 m, ground removal, N points) and\n"
    "augmented on PC1; Adam, lr 1e-3 x 0.7 every 200,000 samples (floor 1e-5), the BatchNorm\n"
    "momentum schedule, the multi-level loss with learnable s_x, s_q. Writes to --out:\n"
    "  checkpoint.pt   model, optimiser, step, random state (every --checkpoint-every steps; --resume)\n"
    "  best.pwclo      the best model on the validation split by mean t_rel (needs --val)\n"
    "  validated/      with --keep-validated: the model of every validation, step_NNNNNNN.pwclo\n"
    "  final.pwclo     the model at the end\n"
    "  train_log.csv   step, loss per level, s_x, s_q, lr, samples/s, peak RSS;  loss.png\n"
    "  val_log.csv     validation t_rel / r_rel (segments 100..800 m, or 10..80 m on short paths)\n\n"
    "Distributed (c10d Gloo): --nproc N on one machine, or the usual RANK, WORLD_SIZE, MASTER_ADDR,\n"
    "MASTER_PORT environment on each machine (one process each); every rank reads its own shard of\n"
    "--batch-size pairs a step (the global batch: N x --batch-size) and gradients are averaged;\n"
    "BatchNorm uses each rank's pairs unless --sync-batchnorm (then N ranks of B pairs train as one\n"
    "process of N B).\n\n"
    "Examples:\n"
    "  pwclo_train --dataset /data/kitti --train 00-06 --val 07 --out runs/paper\n"
    "  pwclo_train --dataset data/synth --train 00-05 --val 06 --num-points 2048 --out runs/small\n"
    "  pwclo_train --dataset data/synth --train 00-05 --out runs/small --resume\n"
    "  pwclo_train --dataset data/synth --train 00-05 --num-points 4096 --init models/pwclo_default.pwclo \\\n"
    "      --lr 2e-5 --out runs/fine4096\n"
    "  pwclo_train --dataset data/synth --train 00-05 --nproc 2 --threads 1 --batch-size 4 --out runs/ddp\n"
    "  pwclo_train --dataset data/synth --train 00-05 --num-points 2048 --ablate no-mask --out runs/no_mask\n";

/// What the command line gives: the trainer's options and what main turns into them.
struct TrainArgs {
  pcl_pwclo::TrainOptions o;
  std::string train = "00-06", val, mode = "paper";
  int num_points = 8192, nproc = 1;
  double time_limit_min = 0;
  std::vector<std::string> ablations;
  bool no_augment = false, quiet = false;
  pcl_pwclo::tools::AugmentationFlags augmentation_flags;
};

/// The data and the model: what is trained on, validated on, and of which size and kind.
void addDataOptions(CLI::App& app, TrainArgs& a) {
  pcl_pwclo::TrainOptions& o = a.o;
  app.add_option("--dataset", o.dataset_root, "dataset root in KITTI layout")->required();
  app.add_option("--train", a.train, "training sequences, e.g. 00-06 or 00,02,05")->capture_default_str();
  app.add_option("--val", a.val, "validation sequences for model selection (never the test split)");
  app.add_option("--out", o.out_dir, "output folder")->capture_default_str();
  app.add_option("--mode", a.mode, "paper | paper-no-centre | release")->capture_default_str();
  app.add_option("--num-points", a.num_points, "N points per scan; below 8192 every level is scaled (a reduced model)")
      ->capture_default_str();
  app.add_option("--mask-supervision", o.mask_supervision,
                 "weight of the embedding-mask supervision with pwclo_synth's moving-object labels "
                 "(src/nn/mask_supervision.h; not in the paper): the mask's weight on moving points "
                 "is pushed to 0; needs ROOT/sequences/NN/labels; 0: the paper's loss alone")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--ablate", a.ablations,
                 "train an ablation of the paper's Table 3 (repeatable): no-mask, independent-masks, "
                 "no-pose-warping, no-warp-refinement, first-embedding-last-level; stored in the model file");
  app.add_flag("--no-augment", a.no_augment, "no augmentation of PC1");
  a.augmentation_flags.add(app);
}

/// The optimisation: batch, length, learning rate, and where a run starts from.
void addScheduleOptions(CLI::App& app, TrainArgs& a) {
  pcl_pwclo::TrainOptions& o = a.o;
  app.add_option("--batch-size", o.batch_size, "pairs per step and rank")->capture_default_str();
  app.add_option("--epochs", o.max_epochs, "epochs (when --steps is 0)")->capture_default_str();
  app.add_option("--steps", o.max_steps, "optimiser steps to train to (0: from --epochs)")->capture_default_str();
  app.add_option("--lr", o.learning_rate, "initial learning rate")->capture_default_str();
  app.add_option("--lr-decay-samples", o.lr_decay_samples, "samples between x0.7 learning-rate decays")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "seed of weights, order, sampling and augmentation")->capture_default_str();
  app.add_flag("--resume", o.resume, "continue exactly from --out/checkpoint.pt");
  app.add_option("--init", o.init_model,
                 "start a new run from this model file's weights (a fine-tune; Adam and the step start at 0); "
                 "the model may be of another N than --num-points (its levels are re-scaled)")
      ->check(CLI::ExistingFile)
      ->excludes("--resume");
  app.add_option("--time-limit", a.time_limit_min,
                 "minutes of wall time, then stop after the current step as at the end (validation, checkpoint, "
                 "final model; SIGINT / SIGTERM do the same); 0: none")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

/// What the run writes (checkpoints, validations, logs) and what it runs on.
void addRunOptions(CLI::App& app, TrainArgs& a) {
  pcl_pwclo::TrainOptions& o = a.o;
  app.add_option("--checkpoint-every", o.checkpoint_every, "steps between checkpoints")->capture_default_str();
  app.add_option("--validate-every", o.validate_every, "steps between validations (0: at the end)")
      ->capture_default_str();
  app.add_flag("--keep-validated", o.keep_validated,
               "also keep the model of every validation in --out/validated/step_NNNNNNN.pwclo");
  app.add_option("--precise-bn", o.precise_bn_batches,
                 "validate and save models with BatchNorm statistics averaged over this many training batches "
                 "(0: as training left them; the checkpoint keeps the run's own)")
      ->capture_default_str();
  app.add_option("--log-every", o.log_every, "steps between log rows")->capture_default_str();
  app.add_option("--workers", o.workers, "data-pipeline threads")->capture_default_str();
  app.add_option("--threads", o.threads, "libtorch threads per process (0: all cores / nproc)")->capture_default_str();
  app.add_option("--device", o.device, "cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--nproc", a.nproc, "data-parallel processes on this machine")->capture_default_str();
  app.add_flag("--sync-batchnorm", o.sync_batchnorm,
               "with several ranks, BatchNorm statistics over every rank's pairs (N ranks of B train as one "
               "process of N B; slower on the CPU: docs/network.md, \"Training notes\"); default: each rank's own");
  app.add_flag("--quiet", a.quiet, "no progress line");
}

/// The sequences, the model configuration and the augmentation from the parsed command line.
void configureTraining(TrainArgs& a) {
  pcl_pwclo::TrainOptions& o = a.o;
  o.train_sequences = pcl_pwclo::parseSequenceList(a.train);
  if (!a.val.empty()) o.val_sequences = pcl_pwclo::parseSequenceList(a.val);
  const pcl_pwclo::nn::Mode m = pcl_pwclo::nn::parseMode(a.mode);
  o.model = a.num_points == 8192 ? pcl_pwclo::nn::ModelConfig{} : pcl_pwclo::nn::ModelConfig::reduced(a.num_points, m);
  o.model.mode = m;
  for (const std::string& ablation : a.ablations) pcl_pwclo::nn::applyAblation(o.model, ablation);
  const pcl_pwclo::tools::AugmentationFlags& f = a.augmentation_flags;
  if (a.no_augment && (f.mirror || f.mount_yaw || f.max_frame_gap > 1))
    throw pcl_pwclo::Error(std::string(f.mirror      ? "--mirror-augmentation"
                                       : f.mount_yaw ? "--mount-yaw-augmentation"
                                                     : "--max-frame-gap " + std::to_string(f.max_frame_gap)) +
                           " is part of the augmentation, which --no-augment turns off: give one of the two");
  o.augment = !a.no_augment;
  a.augmentation_flags.apply(o.augmentation);
  a.augmentation_flags.apply(o.preprocess);
  a.augmentation_flags.apply(o.model);
  o.progress = !a.quiet;
}

/// The ranks of a --nproc run (spawned by rank 0), this process's rank and its threads.
void configureRanks(TrainArgs& a, char** argv, std::vector<pid_t>& children) {
  pcl_pwclo::TrainOptions& o = a.o;
  if (a.nproc > 1 && !std::getenv("PWCLO_TRAIN_CHILD")) {
    std::filesystem::create_directories(o.out_dir);
    const std::string rendezvous = (std::filesystem::path(o.out_dir) / ".rendezvous").string();
    std::filesystem::remove(rendezvous);
    children = spawnRanks(a.nproc, rendezvous, argv);
  }
  o.rank = envInt("RANK", 0);
  o.world_size = envInt("WORLD_SIZE", 1);
  if (o.threads == 0) o.threads = std::max(1, int(std::thread::hardware_concurrency()) / std::max(1, o.world_size));
  if (o.rank != 0) o.progress = false;
}

void printSummary(const pcl_pwclo::TrainSummary& s) {
  std::printf("trained %lld steps (%lld samples) in %.0f s; final loss %.4f; peak RSS %.0f MiB\n", (long long)s.steps,
              (long long)s.samples, s.wall_s, s.final_loss, s.peak_rss_mib);
  if (s.stopped_early) std::printf("stopped early (time limit or signal); continue with --resume\n");
  std::printf("final model: %s\n", s.final_model.c_str());
  if (!s.best_model.empty())
    std::printf("best model: %s (validation t_rel %.3f %%)\n", s.best_model.c_str(), s.best_val_t_rel_pct);
}

/// 0 when every spawned rank exited with 0.
int waitForRanks(const std::vector<pid_t>& children) {
  int status = 0;
  for (pid_t c : children) {
    int st = 0;
    waitpid(c, &st, 0);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) status = 1;
  }
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription};
  TrainArgs args;
  addDataOptions(app, args);
  addScheduleOptions(app, args);
  addRunOptions(app, args);
  CLI11_PARSE(app, argc, argv);

  std::vector<pid_t> children;
  const int rc = pcl_pwclo::tools::runTool(
      "pwclo_train",
      [&]() -> int {
        configureTraining(args);
        configureRanks(args, argv, children);
        args.o.time_limit_s = args.time_limit_min * 60.0;
        args.o.stop_requested = &g_stop;
        installStopHandlers();
        const pcl_pwclo::TrainSummary s = pcl_pwclo::train(args.o);
        if (args.o.rank == 0) printSummary(s);
        return 0;
      },
      [&] {
        for (pid_t c : children) kill(c, SIGTERM);
      });
  if (rc != 0) return rc;
  return waitForRanks(children);
}
