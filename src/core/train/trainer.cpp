// pwclo_train's engine: data pipeline, optimiser and schedules, checkpoints and exact resume,
// validation by the KITTI metric, logs (paper "Implementation"; docs/spec/network-spec.md §2-§3).
#include "pcl_pwclo/core/trainer.h"

#include <sys/resource.h>

#include <ATen/CPUGeneratorImpl.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/file_io.h"
#include "pcl_pwclo/core/logging.h"
#include "pcl_pwclo/core/metrics.h"
#include "pcl_pwclo/core/metrics_plot.h"
#include "pcl_pwclo/core/pair_loader.h"
#include "pcl_pwclo/core/pose_estimator.h"
#include "pcl_pwclo/core/progress.h"
#include "pcl_pwclo/nn/interop.h"
#include "pcl_pwclo/nn/mask_supervision.h"
#include "pcl_pwclo/nn/mlp.h"
#include "pcl_pwclo/nn/pwclo_net.h"
#include "pcl_pwclo/nn/weights_io.h"
#include "pcl_pwclo/train/batch_tensors.h"
#include "pcl_pwclo/train/distributed.h"
#include "pcl_pwclo/train/precise_batchnorm.h"

namespace pwclo {
namespace fs = std::filesystem;

double learningRateAt(const TrainOptions& o, std::int64_t samples) {
  const double lr = o.learning_rate * std::pow(o.lr_decay, std::floor(double(samples) / double(o.lr_decay_samples)));
  return std::max(lr, o.lr_min);
}

double batchNormMomentumAt(std::int64_t samples) {
  const double decay = std::min(0.99, 1.0 - 0.5 * std::pow(0.5, std::floor(double(samples) / 200000.0)));
  return 1.0 - decay;
}

namespace {

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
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

const char* kLogHeader = "step,epoch,samples,loss,loss_l0,loss_l1,loss_l2,loss_l3,s_x,s_q,lr,bn_momentum,samples_per_s,peak_rss_mib,loss_mask\n";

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
                                           {std::int64_t(net->config.serialize().size())}, torch::kChar).clone());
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
    if (text != net->config.serialize()) {
      throw Error(path + ": the checkpoint holds another model config than the options given; resume with the "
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

PairLoaderOptions trainingLoaderOptions(const TrainOptions& o) {
  PairLoaderOptions lo;
  lo.batch_size = o.batch_size;
  lo.workers = o.workers;
  lo.seed = o.seed;
  lo.augment = o.augment;
  lo.rank = std::size_t(o.rank);
  lo.world_size = std::size_t(o.world_size);
  return lo;
}

TrainSummary train(const TrainOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  if (o.batch_size == 0) throw Error("--batch-size must be at least 1");
  if (o.mask_supervision < 0 || !std::isfinite(o.mask_supervision))
    throw Error("--mask-supervision must be a finite weight >= 0, got " + std::to_string(o.mask_supervision));
  if (o.threads > 0) torch::set_num_threads(o.threads);
  tuneAllocatorForInference();  // keeps glibc from re-mapping every layer's buffers each step (2x)
  const torch::Device device = nn::parseDevice(o.device);
  o.model.validate();
  const bool writer = o.rank == 0;

  // Output folder: must be writable before hours of work start.
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  const std::string probe = (fs::path(o.out_dir) / ".write_test").string();
  { std::ofstream f(probe); if (!f) throw Error(o.out_dir + ": the output folder is not writable; choose another --out"); }
  fs::remove(probe, ec);

  PreprocessOptions pre = o.preprocess;
  pre.num_points = o.model.num_points;
  PairDataset train_set(o.dataset_root, o.train_sequences, pre, o.augmentation);
  train_set.loadMotionLabels(o.mask_supervision > 0);
  std::unique_ptr<PairDataset> val_set;
  if (!o.val_sequences.empty()) {
    for (const auto& v : o.val_sequences)
      for (const auto& t : o.train_sequences)
        if (v == t) throw Error("sequence " + v + " is in both the training and the validation split; keep them apart");
    val_set = std::make_unique<PairDataset>(o.dataset_root, o.val_sequences, pre, o.augmentation);
  }

  torch::manual_seed(o.seed);
  nn::PwcloNet net(o.model);
  net->to(device);
  net->train();
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.learning_rate).betas({0.9, 0.999}).eps(1e-8));

  Distributed dist(o.rank, o.world_size);
  const std::string ckpt = (fs::path(o.out_dir) / "checkpoint.pt").string();
  Resumed start;
  if (o.resume) {
    if (!fs::exists(ckpt, ec)) throw Error(ckpt + ": --resume given but there is no checkpoint in " + o.out_dir);
    start = loadCheckpoint(ckpt, net, opt);
  } else {
    dist.broadcastParameters(*net);  // every rank starts from rank 0's weights
  }

  const PairLoaderOptions lo = trainingLoaderOptions(o);
  // Batches per epoch of this rank, to place the resumed step.
  const std::size_t per_epoch = PairLoader::countBatches(train_set.size(), lo);
  if (per_epoch == 0) {
    throw Error("the training split has " + std::to_string(train_set.size()) + " pairs, fewer than one batch of " +
                std::to_string(o.batch_size) + " per rank; use a smaller --batch-size or more data");
  }
  PairLoader loader(train_set, lo, std::size_t(start.step) / per_epoch, std::size_t(start.step) % per_epoch);

  const std::int64_t global_batch = std::int64_t(o.batch_size) * o.world_size;
  const std::int64_t max_steps = o.max_steps > 0 ? o.max_steps : o.max_epochs * std::int64_t(per_epoch);
  const std::string log_path = (fs::path(o.out_dir) / "train_log.csv").string();
  const std::string val_path = (fs::path(o.out_dir) / "val_log.csv").string();
  if (writer) {
    truncateLog(log_path, start.step, kLogHeader);
    truncateLog(val_path, start.step, "step,samples,val_t_rel_pct,val_r_rel_deg_per_100m,lengths\n");
    writeFileAtomic((fs::path(o.out_dir) / "config.txt").string(), [&](std::ostream& f) {
      f << o.model.serialize() << "dataset=" << o.dataset_root << "\nbatch_size=" << o.batch_size
        << "\nworld_size=" << o.world_size << "\nseed=" << o.seed << "\ndevice=" << o.device
        << "\nmask_supervision=" << o.mask_supervision << "\n";
    });
  }

  TrainSummary summary;
  double best_val = start.best_val;
  std::int64_t step = start.step;
  Progress bar("training", std::size_t(max_steps - step), "steps", o.progress && writer);
  auto window_start = std::chrono::steady_clock::now();
  std::int64_t window_samples = 0;
  double last_loss = 0;
  // Models that leave the run (validated, best, final) carry precise BatchNorm statistics when
  // asked; the training state (and so the checkpoint) keeps its own.
  PairLoaderOptions bn_lo = lo;
  bn_lo.seed = o.seed + 0x9e3779b9ULL;  // its own batches, the same at every call
  bn_lo.rank = 0;
  bn_lo.world_size = 1;
  auto withPreciseBatchNorm = [&](const std::function<void()>& use) {
    if (o.precise_bn_batches == 0) return use();
    SavedBatchNormStats training_stats(*net);
    recalibrateBatchNorm(net, train_set, bn_lo, o.precise_bn_batches, device, o.progress);
    use();
    training_stats.restore();
  };
  auto validateAndKeep = [&]() {
    const Validation v = validate(net, *val_set, device, o.progress);
    char row[256];
    std::snprintf(row, sizeof row, "%lld,%lld,%.6f,%.6f,\"%s\"\n", (long long)step, (long long)(step * global_batch),
                  v.t_rel_pct, v.r_rel, v.lengths.c_str());
    std::ofstream(val_path, std::ios::app) << row;
    if (o.keep_validated) {
      const fs::path dir = fs::path(o.out_dir) / "validated";
      fs::create_directories(dir);
      char name[64];
      std::snprintf(name, sizeof name, "step_%07lld.pwclo", (long long)step);
      nn::saveWeights(net, (dir / name).string());
    }
    if (v.t_rel_pct >= 0 && (best_val < 0 || v.t_rel_pct < best_val)) {
      best_val = v.t_rel_pct;
      nn::saveWeights(net, (fs::path(o.out_dir) / "best.pwclo").string());
    }
  };
  auto runValidation = [&]() {
    if (!val_set || !writer) return;
    withPreciseBatchNorm([&] { validateAndKeep(); });
  };

  while (step < max_steps) {
    const std::int64_t samples = step * global_batch;
    const double lr = learningRateAt(o, samples);
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    nn::setBatchNormMomentum(*net, batchNormMomentumAt(samples));

    const std::vector<PairSample> batch = loader.next();
    const BatchTensors t = toTensors(batch, device);
    opt.zero_grad();
    const nn::Pyramid pyramid1 = net->encode(t.pc1);
    const nn::PwcloOutput out = net->forward(pyramid1, net->encode(t.pc2));
    nn::LossTerms L = net->loss->forward(out, t.q_gt, t.t_gt);
    double mask_loss = 0.0;
    if (o.mask_supervision > 0) {
      const auto term = nn::maskSupervisionLoss(out, pyramid1, t.moving1);
      mask_loss = term.item<double>();
      L.total = L.total + o.mask_supervision * term;
    }
    L.total.backward();
    dist.allReduceGradients(*net);
    opt.step();
    ++step;
    window_samples += global_batch;
    last_loss = L.total.item<double>();
    if (!std::isfinite(last_loss)) {
      throw Error("the loss became " + std::to_string(last_loss) + " at step " + std::to_string(step) +
                  "; lower --lr or check the data (the last checkpoint is " + ckpt + ")");
    }
    bar.advance();
    if (writer && (step % o.log_every == 0 || step == max_steps)) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - window_start).count();
      auto lv = [&](int l) { return L.level[l].defined() ? L.level[l].item<double>() : 0.0; };
      char row[512];
      std::snprintf(row, sizeof row, "%lld,%zu,%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3e,%.4f,%.3f,%.1f,%.6f\n",
                    (long long)step, loader.epoch(), (long long)(step * global_batch), last_loss, lv(0), lv(1), lv(2), lv(3),
                    net->loss->s_x.item<double>(), net->loss->s_q.item<double>(), lr, batchNormMomentumAt(samples),
                    secs > 0 ? double(window_samples) / secs : 0.0, peakRssMiB(), mask_loss);
      std::ofstream(log_path, std::ios::app) << row;
      window_start = std::chrono::steady_clock::now();
      window_samples = 0;
    }
    if (o.validate_every > 0 && step % o.validate_every == 0) runValidation();
    if (writer && (step % o.checkpoint_every == 0 || step == max_steps)) {
      saveCheckpoint(ckpt, net, opt, step, best_val);
      writeLossPlot(o.out_dir);
    }
    bool stop = o.stop_requested && o.stop_requested->load();
    stop = stop || (o.time_limit_s > 0 &&
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count() >= o.time_limit_s);
    if (dist.anyRank(stop) && step < max_steps) {
      summary.stopped_early = true;
      break;
    }
  }
  bar.finish();
  if (writer) {
    // The last validation (unless this step had one) and the final model share one recalibration.
    const bool validate_now = val_set && (o.validate_every == 0 || step % o.validate_every != 0);
    summary.final_model = (fs::path(o.out_dir) / "final.pwclo").string();
    withPreciseBatchNorm([&] {
      if (validate_now) validateAndKeep();
      nn::saveWeights(net, summary.final_model);
    });
    saveCheckpoint(ckpt, net, opt, step, best_val);
    if (best_val >= 0) summary.best_model = (fs::path(o.out_dir) / "best.pwclo").string();
    writeLossPlot(o.out_dir);
  }
  summary.steps = step;
  summary.samples = step * global_batch;
  summary.final_loss = last_loss;
  summary.best_val_t_rel_pct = best_val;
  summary.peak_rss_mib = peakRssMiB();
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace pwclo
