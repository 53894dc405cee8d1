// One run of pwclo_train's engine, step by step: data pipeline, optimiser and schedules,
// checkpoints and exact resume, validation by the KITTI metric, logs (paper "Implementation";
// docs/spec/network-spec.md §2-§3).
#include "train/training_run.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nn/interop.h"
#include "nn/mask_supervision.h"
#include "nn/mlp.h"
#include "nn/weights_io.h"
#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/metrics/plot.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/util/clock.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/logging.h"
#include "train/batch_tensors.h"
#include "train/precise_batchnorm.h"
#include "util/memory.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

/// Seconds since `start_ms` (a pcl_pwclo::nowMs()).
double secondsSince(double start_ms) {
  return (nowMs() - start_ms) / 1000.0;
}

/// Segment lengths for validation: KITTI's 100..800 m when the path is long enough, else 10..80 m.
MetricOptions validationMetric(double path_m) {
  MetricOptions m;
  if (path_m < 900.0) m.lengths_m = {10, 20, 30, 40, 50, 60, 70, 80};
  return m;
}

struct Validation {
  double t_rel_pct = -1, r_rel = -1;
  std::string lengths;
};

/// Odometry over every validation sequence in eval mode (deterministic sampling, as the authors'
/// test mode), then the mean over sequences of t_rel.
Validation validate(nn::PwcloNet& net, const PairDataset& val, const torch::Device& device, bool progress) {
  torch::NoGradGuard no_grad;
  net->eval();
  std::vector<ErrorMean> per_seq_t;
  Validation v;
  for (std::size_t s = 0; s < val.sequences().size(); ++s) {
    const KittiSequence& seq = val.sequence(s);
    std::vector<SE3> lidar{SE3::Identity()};
    Progress bar("validating " + seq.sequence(), seq.size() - 1, "pairs", progress);
    std::size_t first_index = 0;
    for (std::size_t i = 0; i < s; ++i) first_index += val.sequence(i).size();
    for (std::size_t j = 1; j < seq.size(); ++j) {
      Rng rng(3);  // test mode: the same sampling seed for every pair
      const PairSample p = val.get(first_index + j, rng, false);
      std::vector<PairSample> one{p};
      const BatchTensors t = toTensors(one, device);
      const auto out = net->forward(t.pc1, t.pc2);
      lidar.push_back(lidar.back() * nn::poseFromTensors(out.q(), out.t()));
      bar.advance();
    }
    bar.finish();
    std::vector<SE3> cam;
    for (const auto& P : lidar) cam.push_back(lidarToCamera(P, seq.calibration().Tr));
    const MetricOptions m = validationMetric(pathLength(seq.posesCamera()));
    v.lengths = m.describeLengths();
    per_seq_t.push_back(meanOfRecords(segmentErrors(seq.posesCamera(), cam, m)));
  }
  const ErrorMean mean = meanOfSequences(per_seq_t);
  if (mean.hasValue()) {
    v.t_rel_pct = mean.t_rel_pct;
    v.r_rel = mean.r_rel_deg_per_100m;
  }
  net->train();
  return v;
}

void writeLossPlot(const std::string& out_dir) {
  if (!gnuplotAvailable()) return;
  const std::string png = (fs::path(out_dir) / "loss.png").string();
  const std::string script = (fs::path(out_dir) / "loss.gp").string();
  writeFileAtomic(script, [&](std::ostream& o) {
    o << "set terminal pngcairo size 1000,600\nset output '" << png << ".tmp'\n"
      << "set datafile separator ','\nset key autotitle columnhead\nset xlabel 'step'\nset ylabel 'loss'\n"
      << "set grid\nplot '" << (fs::path(out_dir) / "train_log.csv").string()
      << "' using 1:4 with lines title 'total', '' using 1:5 with lines title 'l0 (output)', "
      << "'' using 1:8 with lines title 'l3 (coarse)'\n";
  });
  const std::string cmd = "gnuplot '" + script + "' 2>/dev/null && mv '" + png + ".tmp' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) warn(png + ": gnuplot failed; the CSV log is unaffected");
}

const char* kLogHeader =
    "step,epoch,samples,loss,loss_l0,loss_l1,loss_l2,loss_l3,s_x,s_q,lr,bn_momentum,samples_per_s,peak_rss_mib,loss_"
    "mask\n";

/// Keeps the log rows up to `step` (a resumed run rewrites what came after its checkpoint).
void truncateLog(const std::string& path, std::int64_t step, const std::string& header) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    writeFileAtomic(path, [&](std::ostream& o) { o << header; });
    return;
  }
  std::istringstream in(readFileBytes(path));
  std::string line, kept;
  std::getline(in, line);
  kept = header;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (std::stoll(line.substr(0, line.find(','))) <= step) kept += line + "\n";
  }
  writeFileAtomic(path, [&](std::ostream& o) { o << kept; });
}

void saveCheckpoint(const std::string& path, nn::PwcloNet& net, torch::optim::Adam& opt, std::int64_t step,
                    double best_val) {
  torch::serialize::OutputArchive archive, model, optim;
  net->save(model);
  opt.save(optim);
  archive.write("format", torch::tensor({std::int64_t(1)}));
  archive.write("config", torch::from_blob(const_cast<char*>(net->config.serialize().data()),
                                           {std::int64_t(net->config.serialize().size())}, torch::kChar)
                              .clone());
  archive.write("model", model);
  archive.write("optimizer", optim);
  archive.write("step", torch::tensor({step}));
  archive.write("best_val", torch::tensor({best_val}, torch::kDouble));
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  archive.write("torch_rng", gen.get_state());
  const std::string tmp = path + ".tmp";
  archive.save_to(tmp);
  fs::rename(tmp, path);
}

struct Resumed {
  std::int64_t step = 0;
  double best_val = -1;
};

Resumed loadCheckpoint(const std::string& path, nn::PwcloNet& net, torch::optim::Adam& opt) {
  torch::serialize::InputArchive archive, model, optim;
  try {
    archive.load_from(path);
    torch::Tensor config, step, best, rng;
    archive.read("config", config);
    const std::string text(static_cast<const char*>(config.data_ptr()), std::size_t(config.numel()));
    if (nn::ModelConfig::deserialize(text, path).networkKey() != net->config.networkKey()) {
      throw Error(path +
                  ": the checkpoint holds another model config than the options given; resume with the "
                  "options of the run that wrote it (see config.txt beside it)");
    }
    archive.read("model", model);
    net->load(model);
    archive.read("optimizer", optim);
    opt.load(optim);
    archive.read("step", step);
    archive.read("best_val", best);
    archive.read("torch_rng", rng);
    at::Generator gen = at::detail::getDefaultCPUGenerator();
    gen.set_state(rng);
    return {step.item<std::int64_t>(), best.item<double>()};
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    throw Error(path + ": not a readable pwclo_train checkpoint (" + what +
                "); it is truncated or corrupt: delete it to start afresh, or restore a good copy");
  }
}

}  // namespace

TrainingRun::TrainingRun(const TrainOptions& options) : o_(options), start_ms_(nowMs()), writer_(options.rank == 0) {
  checkOptions();
  prepareOutputFolder();
  loadSplits();
  buildModelAndOptimiser();
  resumeOrBroadcast();
  openLoader();
  writeHeaders();
  bar_ = std::make_unique<Progress>("training", std::size_t(max_steps_ - step_), "steps", o_.progress && writer_);
  window_start_ms_ = nowMs();
}

void TrainingRun::checkOptions() {
  if (o_.batch_size == 0) throw Error("--batch-size must be at least 1");
  if (o_.log_every < 1 || o_.checkpoint_every < 1)
    throw Error("--log-every and --checkpoint-every must be at least 1 step, got " + std::to_string(o_.log_every) +
                " and " + std::to_string(o_.checkpoint_every));
  if (o_.mask_supervision < 0 || !std::isfinite(o_.mask_supervision))
    throw Error("--mask-supervision must be a finite weight >= 0, got " + std::to_string(o_.mask_supervision));
  if (o_.threads > 0) torch::set_num_threads(o_.threads);
  tuneAllocatorForInference();  // keeps glibc from re-mapping every layer's buffers each step (2x)
  device_ = nn::parseDevice(o_.device);
  o_.model.validate();
}

// Output folder: must be writable before hours of work start.
void TrainingRun::prepareOutputFolder() {
  std::error_code ec;
  fs::create_directories(o_.out_dir, ec);
  const std::string probe = (fs::path(o_.out_dir) / ".write_test").string();
  {
    std::ofstream f(probe);
    if (!f) throw Error(o_.out_dir + ": the output folder is not writable; choose another --out");
  }
  fs::remove(probe, ec);
  ckpt_path_ = (fs::path(o_.out_dir) / "checkpoint.pt").string();
  log_path_ = (fs::path(o_.out_dir) / "train_log.csv").string();
  val_path_ = (fs::path(o_.out_dir) / "val_log.csv").string();
}

void TrainingRun::loadSplits() {
  PreprocessOptions pre = o_.preprocess;
  pre.num_points = o_.model.num_points;
  pre.level_ground_cut = o_.model.levelGroundCutFor(pre.level_ground_cut);
  train_set_ = std::make_unique<PairDataset>(o_.dataset_root, o_.train_sequences, pre, o_.augmentation);
  train_set_->loadMotionLabels(o_.mask_supervision > 0);
  if (o_.val_sequences.empty()) return;
  for (const auto& v : o_.val_sequences)
    for (const auto& t : o_.train_sequences)
      if (v == t) throw Error("sequence " + v + " is in both the training and the validation split; keep them apart");
  val_set_ = std::make_unique<PairDataset>(o_.dataset_root, o_.val_sequences, pre, o_.augmentation);
}

void TrainingRun::buildModelAndOptimiser() {
  torch::manual_seed(o_.seed);
  net_ = nn::PwcloNet(o_.model);
  net_->to(device_);
  net_->train();
  opt_ = std::make_unique<torch::optim::Adam>(
      net_->parameters(), torch::optim::AdamOptions(o_.learning_rate).betas({0.9, 0.999}).eps(1e-8));
}

// --init: a fine-tune starts from a model file's weights (the same network, possibly at another N).
void TrainingRun::initFromModel() {
  nn::PwcloNet from = nn::loadWeights(o_.init_model);
  if (from->config.num_points != o_.model.num_points) from = nn::withNumPoints(from, o_.model.num_points);
  if (from->config.networkKey() != o_.model.networkKey())
    throw Error(o_.init_model +
                ": --init's model has another configuration than this run's (mode, ablations or "
                "widths; only N may differ): see `pwclo_model --info " +
                o_.init_model + "`");
  nn::copyWeights(from, net_);
}

void TrainingRun::resumeOrBroadcast() {
  dist_ = std::make_unique<Distributed>(o_.rank, o_.world_size);
  if (o_.resume) {
    std::error_code ec;
    if (!fs::exists(ckpt_path_, ec))
      throw Error(ckpt_path_ + ": --resume given but there is no checkpoint in " + o_.out_dir);
    const Resumed start = loadCheckpoint(ckpt_path_, net_, *opt_);
    start_step_ = start.step;
    best_val_ = start.best_val;
  } else {
    if (!o_.init_model.empty()) initFromModel();
    dist_->broadcastParameters(*net_);  // every rank starts from rank 0's weights
  }
  step_ = start_step_;
}

void TrainingRun::openLoader() {
  const PairLoaderOptions lo = trainingLoaderOptions(o_);
  // Batches per epoch of this rank, to place the resumed step.
  const std::size_t per_epoch = PairLoader::countBatches(train_set_->size(), lo);
  if (per_epoch == 0) {
    throw Error("the training split has " + std::to_string(train_set_->size()) + " pairs, fewer than one batch of " +
                std::to_string(o_.batch_size) + " per rank; use a smaller --batch-size or more data");
  }
  loader_ = std::make_unique<PairLoader>(*train_set_, lo, std::size_t(start_step_) / per_epoch,
                                         std::size_t(start_step_) % per_epoch);
  global_batch_ = std::int64_t(o_.batch_size) * o_.world_size;
  max_steps_ = o_.max_steps > 0 ? o_.max_steps : o_.max_epochs * std::int64_t(per_epoch);
  // Models that leave the run (validated, best, final) carry precise BatchNorm statistics when
  // asked; the training state (and so the checkpoint) keeps its own.
  bn_lo_ = lo;
  bn_lo_.seed = o_.seed + 0x9e3779b9ULL;  // its own batches, the same at every call
  bn_lo_.rank = 0;
  bn_lo_.world_size = 1;
}

void TrainingRun::writeHeaders() {
  if (!writer_) return;
  truncateLog(log_path_, start_step_, kLogHeader);
  truncateLog(val_path_, start_step_, "step,samples,val_t_rel_pct,val_r_rel_deg_per_100m,lengths\n");
  writeFileAtomic((fs::path(o_.out_dir) / "config.txt").string(), [&](std::ostream& f) {
    f << o_.model.serialize() << "dataset=" << o_.dataset_root << "\nbatch_size=" << o_.batch_size
      << "\nworld_size=" << o_.world_size << "\nseed=" << o_.seed << "\ndevice=" << o_.device
      << "\nmask_supervision=" << o_.mask_supervision << "\n";
    // Written only when they differ from the paper's, so older runs' config files stay as they were.
    if (o_.augmentation.before_crop) f << "augment_before_crop=1\n";
    if (o_.augmentation.mirror) f << "mirror_augmentation=1\n";
    if (o_.augmentation.mount_yaw) f << "mount_yaw_augmentation=1\n";
    if (o_.augmentation.max_frame_gap > 1) f << "max_frame_gap=" << o_.augmentation.max_frame_gap << "\n";
    if (o_.sync_batchnorm && o_.world_size > 1) f << "sync_batchnorm=1\n";
    if (o_.augmentation.pitch_sigma == 0.0 && o_.augmentation.roll_sigma == 0.0) f << "attitude_augmentation=0\n";
    if (o_.preprocess.level_ground_cut && !o_.model.level_ground_cut) f << "level_ground_cut=1\n";
  });
}

void TrainingRun::trainStep() {
  const std::int64_t samples = step_ * global_batch_;
  lr_ = learningRateAt(o_, samples);
  for (auto& g : opt_->param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr_);
  bn_momentum_ = batchNormMomentumAt(samples);
  nn::setBatchNormMomentum(*net_, bn_momentum_);

  const std::vector<PairSample> batch = loader_->next();
  const BatchTensors t = toTensors(batch, device_);
  opt_->zero_grad();
  // --sync-batchnorm with several ranks: BatchNorm uses the global batch (src/nn/sync_batchnorm.h),
  // W ranks of B pairs train as one process on W B pairs. Only here: validation and precise
  // BatchNorm run on rank 0 alone.
  const CrossRankBatchNorm sync(*net_, *dist_, o_.sync_batchnorm);
  const nn::Pyramid pyramid1 = net_->encode(t.pc1);
  const nn::PwcloOutput out = net_->forward(pyramid1, net_->encode(t.pc2));
  loss_ = net_->loss->forward(out, t.q_gt, t.t_gt);
  mask_loss_ = 0.0;
  if (o_.mask_supervision > 0) {
    const auto term = nn::maskSupervisionLoss(out, pyramid1, t.moving1);
    mask_loss_ = term.item<double>();
    loss_.total = loss_.total + o_.mask_supervision * term;
  }
  loss_.total.backward();
  dist_->allReduceGradients(*net_);
  opt_->step();
  ++step_;
  window_samples_ += global_batch_;
  last_loss_ = loss_.total.item<double>();
  if (!std::isfinite(last_loss_)) {
    throw Error("the loss became " + std::to_string(last_loss_) + " at step " + std::to_string(step_) +
                "; lower --lr or check the data (the last checkpoint is " + ckpt_path_ + ")");
  }
  bar_->advance();
}

void TrainingRun::logIfDue() {
  if (!writer_ || (step_ % o_.log_every != 0 && step_ != max_steps_)) return;
  const double secs = secondsSince(window_start_ms_);
  auto lv = [&](int l) { return loss_.level[l].defined() ? loss_.level[l].item<double>() : 0.0; };
  char row[512];
  std::snprintf(row, sizeof row, "%lld,%zu,%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3e,%.4f,%.3f,%.1f,%.6f\n",
                (long long)step_, loader_->epoch(), (long long)(step_ * global_batch_), last_loss_, lv(0), lv(1), lv(2),
                lv(3), net_->loss->s_x.item<double>(), net_->loss->s_q.item<double>(), lr_, bn_momentum_,
                secs > 0 ? double(window_samples_) / secs : 0.0, peakRssMiB(), mask_loss_);
  std::ofstream(log_path_, std::ios::app) << row;
  window_start_ms_ = nowMs();
  window_samples_ = 0;
}

void TrainingRun::validateIfDue() {
  if (o_.validate_every <= 0 || step_ % o_.validate_every != 0) return;
  if (!val_set_ || !writer_) return;
  withPreciseBatchNorm([&] { validateAndKeep(); });
}

void TrainingRun::checkpointIfDue() {
  if (writer_ && (step_ % o_.checkpoint_every == 0 || step_ == max_steps_)) writeCheckpoint();
}

bool TrainingRun::stopsEarly() {
  bool stop = o_.stop_requested && o_.stop_requested->load();
  stop = stop || (o_.time_limit_s > 0 && secondsSince(start_ms_) >= o_.time_limit_s);
  stopped_early_ = dist_->anyRank(stop) && step_ < max_steps_;
  return stopped_early_;
}

TrainSummary TrainingRun::finish() {
  bar_->finish();
  TrainSummary summary;
  summary.stopped_early = stopped_early_;
  if (writer_) {
    // The last validation (unless this step had one) and the final model share one recalibration.
    const bool validate_now = val_set_ && (o_.validate_every == 0 || step_ % o_.validate_every != 0);
    summary.final_model = (fs::path(o_.out_dir) / "final.pwclo").string();
    withPreciseBatchNorm([&] {
      if (validate_now) validateAndKeep();
      nn::saveWeights(net_, summary.final_model);
    });
    writeCheckpoint();
    if (best_val_ >= 0) summary.best_model = (fs::path(o_.out_dir) / "best.pwclo").string();
  }
  summary.steps = step_;
  summary.samples = step_ * global_batch_;
  summary.final_loss = last_loss_;
  summary.best_val_t_rel_pct = best_val_;
  summary.peak_rss_mib = peakRssMiB();
  summary.wall_s = secondsSince(start_ms_);
  return summary;
}

void TrainingRun::withPreciseBatchNorm(const std::function<void()>& use) {
  if (o_.precise_bn_batches == 0) return use();
  SavedBatchNormStats training_stats(*net_);
  recalibrateBatchNorm(net_, *train_set_, bn_lo_, o_.precise_bn_batches, device_, o_.progress);
  use();
  training_stats.restore();
}

void TrainingRun::validateAndKeep() {
  const Validation v = validate(net_, *val_set_, device_, o_.progress);
  char row[256];
  std::snprintf(row, sizeof row, "%lld,%lld,%.6f,%.6f,\"%s\"\n", (long long)step_, (long long)(step_ * global_batch_),
                v.t_rel_pct, v.r_rel, v.lengths.c_str());
  std::ofstream(val_path_, std::ios::app) << row;
  if (o_.keep_validated) {
    const fs::path dir = fs::path(o_.out_dir) / "validated";
    fs::create_directories(dir);
    char name[64];
    std::snprintf(name, sizeof name, "step_%07lld.pwclo", (long long)step_);
    nn::saveWeights(net_, (dir / name).string());
  }
  if (v.t_rel_pct >= 0 && (best_val_ < 0 || v.t_rel_pct < best_val_)) {
    best_val_ = v.t_rel_pct;
    nn::saveWeights(net_, (fs::path(o_.out_dir) / "best.pwclo").string());
  }
}

/// checkpoint.pt (the training state, for an exact --resume) and loss.png.
void TrainingRun::writeCheckpoint() {
  saveCheckpoint(ckpt_path_, net_, *opt_, step_, best_val_);
  writeLossPlot(o_.out_dir);
}

}  // namespace pcl_pwclo
