// pwclo_train's engine: the loss falls, a resumed run continues bit-exactly, the schedules, the
// c10d all-reduce, and bad input.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "nn/weights_io.h"
#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/file_io.h"
#include "test_util.h"
#include "train/distributed.h"
#include "world_dataset.h"

using namespace pcl_pwclo;

namespace {
// A small KITTI-layout dataset: a static structured world seen from a sensor moving ~1 m a frame.
void writeDataset(const std::string& root, const std::string& seq, std::size_t frames, std::uint64_t seed) {
  Rng rng(seed);
  Points world(4000, 3);
  for (Eigen::Index i = 0; i < world.rows(); ++i) {
    const int kind = int(rng.below(3));
    const double x = rng.uniform(-25, 40);
    world.row(i) << float(x), float(kind == 0 ? rng.uniform(-20, 20) : (kind == 1 ? 7.0 : -6.0)),
        float(kind == 0 ? -1.0 : rng.uniform(-1.0, 4.0));
  }
  std::vector<SE3> lidar{SE3::Identity()};
  for (std::size_t j = 1; j < frames; ++j)
    lidar.push_back(lidar.back() * makeSE3(quatFromAxisAngle(Vec3::UnitZ(), 0.01 * rng.normal()),
                                           Vec3(0.8 + 0.2 * rng.uniform(), 0, 0)));
  pcl_pwclo::test_util::writeWorldDataset(root, seq, world, lidar);
}

TrainOptions tinyOptions(const std::string& root, const std::string& out) {
  TrainOptions o;
  o.dataset_root = root;
  o.train_sequences = {"00"};
  o.out_dir = out;
  o.model = nn::ModelConfig::reduced(128);
  o.batch_size = 2;
  o.workers = 2;
  o.threads = 1;
  o.max_steps = 6;
  o.checkpoint_every = 3;
  o.validate_every = 0;
  o.log_every = 1;
  o.progress = false;
  return o;
}

std::vector<double> column(const std::string& csv_path, int col) {
  std::istringstream in(readFileBytes(csv_path));
  std::string line;
  std::getline(in, line);
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    for (int c = 0; c <= col; ++c) std::getline(row, cell, ',');
    out.push_back(std::stod(cell));
  }
  return out;
}
}  // namespace

TEST(Schedules, LearningRateAndBatchNormMomentum) {
  TrainOptions o;
  EXPECT_DOUBLE_EQ(learningRateAt(o, 0), 1e-3);
  EXPECT_DOUBLE_EQ(learningRateAt(o, 199999), 1e-3);
  EXPECT_DOUBLE_EQ(learningRateAt(o, 200000), 7e-4);
  EXPECT_NEAR(learningRateAt(o, 1000000), 1e-3 * std::pow(0.7, 5), 1e-15);
  EXPECT_DOUBLE_EQ(learningRateAt(o, 100000000), 1e-5);  // the floor
  EXPECT_DOUBLE_EQ(batchNormMomentumAt(0), 0.5);
  EXPECT_DOUBLE_EQ(batchNormMomentumAt(200000), 0.25);
  EXPECT_NEAR(batchNormMomentumAt(100000000), 0.01, 1e-12);
}

TEST(Trainer, LossFallsThenResumeContinuesBitExactly) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  writeDataset(dir.file("data"), "01", 16, 2);  // ~14 m: validation segments of 10 m
  // 12 steps straight through.
  TrainOptions a = tinyOptions(dir.file("data"), dir.file("a"));
  a.max_steps = 12;
  a.val_sequences = {"01"};
  a.validate_every = 12;
  const TrainSummary sa = train(a);
  EXPECT_EQ(sa.steps, 12);
  const auto loss = column(dir.file("a/train_log.csv"), 3);
  ASSERT_EQ(loss.size(), 12u);
  const double first = (loss[0] + loss[1] + loss[2]) / 3, last = (loss[9] + loss[10] + loss[11]) / 3;
  EXPECT_LT(last, first) << "the loss must fall";
  EXPECT_TRUE(std::filesystem::exists(dir.file("a/best.pwclo")));
  EXPECT_GE(sa.best_val_t_rel_pct, 0.0);
  // 6 steps, stop, resume to 12: the same weights, byte for byte.
  TrainOptions b = a;
  b.out_dir = dir.file("b");
  b.max_steps = 6;
  train(b);
  b.max_steps = 12;
  b.resume = true;
  train(b);
  EXPECT_EQ(readFileBytes(dir.file("a/final.pwclo")), readFileBytes(dir.file("b/final.pwclo")));
  EXPECT_EQ(column(dir.file("b/train_log.csv"), 3), loss);
}

// A stop request (pwclo_train's SIGINT handler) or a time limit ends the run after the current
// step exactly as the end does (checkpoint, final model), and --resume then continues bit-exactly.
TEST(Trainer, AStopRequestOrATimeLimitEndsLikeTheEndAndResumes) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  TrainOptions straight = tinyOptions(dir.file("data"), dir.file("straight"));
  straight.max_steps = 4;
  EXPECT_FALSE(train(straight).stopped_early);

  TrainOptions o = tinyOptions(dir.file("data"), dir.file("stopped"));
  o.max_steps = 4;
  std::atomic<bool> stop{true};
  o.stop_requested = &stop;
  const TrainSummary first = train(o);
  EXPECT_TRUE(first.stopped_early);
  EXPECT_EQ(first.steps, 1);
  EXPECT_TRUE(std::filesystem::exists(dir.file("stopped/final.pwclo")));
  EXPECT_EQ(column(dir.file("stopped/train_log.csv"), 0), std::vector<double>{1});

  stop = false;
  o.resume = true;
  o.time_limit_s = 1e-9;  // one more step, then the limit
  const TrainSummary second = train(o);
  EXPECT_TRUE(second.stopped_early);
  EXPECT_EQ(second.steps, 2);

  o.time_limit_s = 0;
  const TrainSummary third = train(o);
  EXPECT_FALSE(third.stopped_early);
  EXPECT_EQ(third.steps, 4);
  EXPECT_EQ(readFileBytes(dir.file("straight/final.pwclo")), readFileBytes(dir.file("stopped/final.pwclo")));
}

// --precise-bn changes the models that leave the run (validated, best, final) and nothing of the
// run itself: the same losses, the same weights, the checkpoint's own BatchNorm statistics.
TEST(Trainer, PreciseBatchNormChangesTheSavedModelsNotTheRun) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  writeDataset(dir.file("data"), "01", 16, 2);
  TrainOptions plain = tinyOptions(dir.file("data"), dir.file("plain"));
  plain.val_sequences = {"01"};
  plain.validate_every = 3;
  plain.keep_validated = true;
  TrainOptions precise = plain;
  precise.out_dir = dir.file("precise");
  precise.precise_bn_batches = 2;
  train(plain);
  train(precise);
  EXPECT_EQ(column(dir.file("plain/train_log.csv"), 3), column(dir.file("precise/train_log.csv"), 3));
  for (const char* name : {"final.pwclo", "validated/step_0000003.pwclo", "validated/step_0000006.pwclo"}) {
    SCOPED_TRACE(name);
    const nn::PwcloNet a = nn::loadWeights(dir.file("plain") + "/" + name);
    const nn::PwcloNet b = nn::loadWeights(dir.file("precise") + "/" + name);
    for (const auto& p : a->named_parameters(true))
      EXPECT_TRUE(torch::equal(p.value(), b->named_parameters(true)[p.key()])) << p.key();
    bool stats_differ = false;
    for (const auto& buf : a->named_buffers(true))
      stats_differ = stats_differ || !torch::equal(buf.value(), b->named_buffers(true)[buf.key()]);
    EXPECT_TRUE(stats_differ) << "the BatchNorm statistics must be the recalibrated ones";
  }
  // The run's own state: resuming either checkpoint gives the same next steps.
  plain.max_steps = precise.max_steps = 8;
  plain.resume = precise.resume = true;
  plain.precise_bn_batches = precise.precise_bn_batches = 0;
  train(plain);
  train(precise);
  EXPECT_EQ(readFileBytes(dir.file("plain/final.pwclo")), readFileBytes(dir.file("precise/final.pwclo")));
}

// pwclo_synth-style labels for writeDataset's sequences: the wall at y = 7 m (in the world frame,
// which the sensor keeps within a few cm) is "moving object 0", all else static.
void writeWallLabels(const std::string& root, const std::string& seq) {
  const KittiSequence s(root, seq);
  for (std::size_t j = 0; j < s.size(); ++j) {
    const Scan scan = s.scan(j);
    std::vector<std::uint32_t> labels(std::size_t(scan.rows()), 0u);
    for (Eigen::Index i = 0; i < scan.rows(); ++i)
      if (scan(i, 1) > 5.0f) labels[std::size_t(i)] = kLabelMovingFirst;
    writeLabels(labelPath(root, seq, j), labels);
  }
}

TEST(Trainer, MaskSupervisionLowersTheMovingPointsWeight) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 3);
  writeWallLabels(dir.file("data"), "00");
  TrainOptions o = tinyOptions(dir.file("data"), dir.file("out"));
  o.mask_supervision = 10.0;
  o.max_steps = 60;
  o.checkpoint_every = 60;
  train(o);
  const auto mask = column(dir.file("out/train_log.csv"), 14);
  ASSERT_EQ(mask.size(), 60u);
  // Half the points lie on the "moving" wall side: an untrained mask's loss is near
  // 4 levels x -log(1/2) = 2.8; supervision drives it down.
  double first = 0, last = 0;
  for (int i = 0; i < 10; ++i) {
    first += mask[std::size_t(i)] / 10;
    last += mask[mask.size() - 1 - std::size_t(i)] / 10;
  }
  std::printf("[ measured ] mask loss, mean of the first ten steps %.3f, of the last ten %.3f\n", first, last);
  for (double m : mask) EXPECT_TRUE(std::isfinite(m));
  EXPECT_GT(first, 1.0);
  EXPECT_LT(last, 0.8 * first) << "mean of the first ten steps " << first << ", of the last ten " << last;
  // The paper's loss alone (the default) logs 0 in the column.
  TrainOptions plain = tinyOptions(dir.file("data"), dir.file("out_plain"));
  train(plain);
  for (double m : column(dir.file("out_plain/train_log.csv"), 14)) EXPECT_EQ(m, 0.0);
}

TEST(Trainer, MaskSupervisionNeedsLabelsAndAValidWeight) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 5, 1);
  TrainOptions o = tinyOptions(dir.file("data"), dir.file("out"));
  o.mask_supervision = 1.0;
  EXPECT_PWCLO_ERROR(train(o), "labels/0000");
  EXPECT_PWCLO_ERROR(train(o), "--mask-supervision");
  o.mask_supervision = -1.0;
  EXPECT_PWCLO_ERROR(train(o), "--mask-supervision must be a finite weight >= 0, got -1");
}

// --init: a new run starts from a model file's weights, also one trained at another N (re-scaled).
TEST(Trainer, InitStartsFromAModelOfAnotherN) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  TrainOptions a = tinyOptions(dir.file("data"), dir.file("a"));
  train(a);
  TrainOptions b = tinyOptions(dir.file("data"), dir.file("b"));
  b.model = nn::ModelConfig::reduced(256);
  b.init_model = dir.file("a/final.pwclo");
  b.max_steps = 1;
  b.learning_rate = 0.0;  // one step that leaves the parameters where --init put them
  b.lr_min = 0.0;
  train(b);
  auto from = nn::loadWeights(dir.file("a/final.pwclo")), to = nn::loadWeights(dir.file("b/final.pwclo"));
  EXPECT_EQ(to->config.num_points, 256);
  auto pf = from->named_parameters(true);
  std::size_t n = 0;
  for (const auto& p : to->named_parameters(true)) {
    EXPECT_TRUE(torch::equal(p.value(), pf[p.key()])) << p.key();
    ++n;
  }
  EXPECT_GT(n, 50u);
  // Not one random initialisation: a run without --init starts elsewhere.
  TrainOptions c = b;
  c.out_dir = dir.file("c");
  c.init_model.clear();
  train(c);
  auto fresh = nn::loadWeights(dir.file("c/final.pwclo"));
  const std::string key = "set_conv_l0.mlp.fc0.weight";
  ASSERT_TRUE(pf.contains(key));
  EXPECT_FALSE(torch::equal(fresh->named_parameters(true)[key], pf[key]));
  // Another network (release mode) is refused, naming the file.
  TrainOptions d = b;
  d.out_dir = dir.file("d");
  d.model = nn::ModelConfig::reduced(256, nn::Mode::Release);
  EXPECT_PWCLO_ERROR(train(d), "final.pwclo: --init's model has another configuration than this run's");
}

// The command line: --mirror-augmentation, --mount-yaw-augmentation and --max-frame-gap are parts
// of the augmentation that --no-augment turns off.
TEST(Trainer, AugmentationFlagsNeedTheAugmentation) {
  pcl_pwclo::test_util::TempDir dir;
  for (const std::string flag : {"--mirror-augmentation", "--mount-yaw-augmentation", "--max-frame-gap 3"}) {
    const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_train --dataset " + dir.file("none") +
                            " --train 00 --out " + dir.file("out") + " --no-augment " + flag + " > " +
                            dir.file("out.txt") + " 2> " + dir.file("err.txt");
    EXPECT_NE(std::system(cmd.c_str()), 0) << flag;
    const std::string err = pcl_pwclo::readFileBytes(dir.file("err.txt"));
    EXPECT_NE(err.find(flag + " is part of the augmentation, which --no-augment turns off"), std::string::npos) << err;
  }
}

TEST(Trainer, BadInput) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 5, 1);
  TrainOptions o = tinyOptions(dir.file("data"), dir.file("out"));
  o.train_sequences = {};
  EXPECT_PWCLO_ERROR(train(o), "the split has no sequence");
  o.train_sequences = {"00"};
  o.val_sequences = {"00"};
  EXPECT_PWCLO_ERROR(train(o), "in both the training and the validation split");
  o.val_sequences = {};
  std::filesystem::remove(dir.file("data/poses/00.txt"));
  EXPECT_PWCLO_ERROR(train(o), "has no ground truth");
  writeDataset(dir.file("data"), "00", 5, 1);
  pcl_pwclo::test_util::writeText(dir.file("out/checkpoint.pt"), "garbage, not a checkpoint");
  o.resume = true;
  EXPECT_PWCLO_ERROR(train(o), "not a readable pwclo_train checkpoint");
  o.resume = false;
  pcl_pwclo::test_util::writeText(dir.file("blocker"), "x");
  o.out_dir = dir.file("blocker/out");
  EXPECT_PWCLO_ERROR(train(o), "not writable");
  o.out_dir = dir.file("out2");
  o.batch_size = 64;
  EXPECT_PWCLO_ERROR(train(o), "fewer than one batch");
  o.batch_size = 2;
  o.log_every = 0;  // a step count: 0 would divide by zero
  EXPECT_PWCLO_ERROR(train(o), "--log-every and --checkpoint-every must be at least 1 step, got 0 and");
  o.log_every = 1;
  o.checkpoint_every = 0;
  EXPECT_PWCLO_ERROR(train(o), "must be at least 1 step, got 1 and 0");
}

TEST(DistributedTest, AllReduceAveragesGradientsLikeOneProcessOnTheCombinedBatch) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string store = dir.file("rendezvous");
  setenv("PWCLO_DIST_FILE", store.c_str(), 1);
  torch::manual_seed(0);
  const auto x = torch::randn({8, 5}), y = torch::randn({8, 2});
  torch::nn::Linear reference(5, 2);
  // One process, the whole batch.
  torch::nn::Linear single(5, 2);
  {
    torch::NoGradGuard ng;
    single->weight.copy_(reference->weight);
    single->bias.copy_(reference->bias);
  }
  torch::mse_loss(single->forward(x), y).backward();
  // Two ranks (threads here), half the batch each; rank 1 starts from other weights and gets rank 0's.
  std::vector<torch::Tensor> grads(2), weights(2);
  auto rank = [&](int r) {
    torch::nn::Linear m(5, 2);
    if (r == 0) {
      torch::NoGradGuard ng;
      m->weight.copy_(reference->weight);
      m->bias.copy_(reference->bias);
    }
    Distributed dist(r, 2);
    dist.broadcastParameters(*m);
    torch::mse_loss(m->forward(x.slice(0, 4 * r, 4 * r + 4)), y.slice(0, 4 * r, 4 * r + 4)).backward();
    dist.allReduceGradients(*m);
    grads[r] = m->weight.grad().clone();
    weights[r] = m->weight.detach().clone();
  };
  std::thread t0(rank, 0), t1(rank, 1);
  t0.join();
  t1.join();
  unsetenv("PWCLO_DIST_FILE");
  EXPECT_TRUE(torch::equal(weights[0], weights[1]));
  EXPECT_TRUE(torch::equal(grads[0], grads[1]));
  EXPECT_TRUE(torch::allclose(grads[0], single->weight.grad(), 1e-6, 1e-7));
}

// Two ranks (threads over c10d Gloo) train one run end to end with synchronised BatchNorm
// (src/nn/sync_batchnorm.h): the global batch is both ranks' pairs, and the validation and precise
// BatchNorm on rank 0 alone do not wait for the other rank (they run without the synchronisation).
TEST(DistributedTest, TwoRanksTrainValidateAndRecalibrateTogether) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  writeDataset(dir.file("data"), "01", 16, 2);
  setenv("PWCLO_DIST_FILE", dir.file("rendezvous").c_str(), 1);
  std::vector<TrainSummary> summaries(2);
  auto rank = [&](int r) {
    TrainOptions o = tinyOptions(dir.file("data"), dir.file("run"));
    o.rank = r;
    o.world_size = 2;
    o.val_sequences = {"01"};
    o.validate_every = 3;
    o.precise_bn_batches = 2;
    o.sync_batchnorm = true;
    summaries[r] = train(o);
  };
  std::thread t0(rank, 0), t1(rank, 1);
  t0.join();
  t1.join();
  unsetenv("PWCLO_DIST_FILE");
  EXPECT_EQ(summaries[0].steps, 6);
  EXPECT_EQ(summaries[1].steps, 6);
  EXPECT_EQ(summaries[0].samples, 6 * 2 * 2);  // 6 steps of 2 pairs on each of 2 ranks
  const auto samples = column(dir.file("run/train_log.csv"), 2);
  ASSERT_EQ(samples.size(), 6u);
  EXPECT_EQ(samples.back(), 24.0);
  EXPECT_EQ(column(dir.file("run/val_log.csv"), 0), (std::vector<double>{3, 6}));
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/final.pwclo")));
  EXPECT_NE(readFileBytes(dir.file("run/config.txt")).find("sync_batchnorm=1"), std::string::npos);
}

// The synchronised result, not only the counts: two ranks of 2 pairs each (threads over c10d Gloo,
// synchronised BatchNorm, the gradients all-reduced) train the parameters of one process on the
// global batch of 4 (the loader gives rank r the global batches r, r + 2, ..., each sample drawn
// from its position alone, so both see the same pairs with the same augmentation). Not to float
// rounding: Adam's first steps move every parameter by about +-lr whatever its gradient's size,
// so the entries whose gradients are rounding-sized (the synchronised BatchNorm sums in another
// order; the biases before a BatchNorm, zero but for rounding) move either way. Measured after 4
// steps: |difference| / |training's move| = 0.147 (repeatable; 1 % of the weights' moves flip),
// and 1.07 without the gradient all-reduce (rank 0 training on its half alone): tolerance 0.3.
TEST(DistributedTest, TwoRanksTrainTheParametersOfOneProcessOnTheWholeBatch) {
  pcl_pwclo::test_util::TempDir dir;
  writeDataset(dir.file("data"), "00", 12, 1);
  // One start for both, from a file (--init): the ranks here are threads of one process, whose
  // random initialisations draw from the one global generator at the same time. No dropout: its
  // masks come from that generator too.
  TrainOptions one = tinyOptions(dir.file("data"), dir.file("one"));
  one.model.dropout = 0.0;
  torch::manual_seed(5);
  nn::saveWeights(nn::PwcloNet(one.model), dir.file("init.pwclo"));
  one.init_model = dir.file("init.pwclo");
  one.batch_size = 4;
  one.max_steps = 4;
  train(one);
  setenv("PWCLO_DIST_FILE", dir.file("rendezvous").c_str(), 1);
  std::vector<TrainSummary> summaries(2);
  auto rank = [&](int r) {
    TrainOptions o = tinyOptions(dir.file("data"), dir.file("two"));
    o.model.dropout = 0.0;
    o.init_model = dir.file("init.pwclo");
    o.max_steps = 4;
    o.rank = r;
    o.world_size = 2;
    o.sync_batchnorm = true;
    summaries[std::size_t(r)] = train(o);
  };
  std::thread t0(rank, 0), t1(rank, 1);
  t0.join();
  t1.join();
  unsetenv("PWCLO_DIST_FILE");
  ASSERT_EQ(summaries[0].steps, 4);
  nn::PwcloNet a = nn::loadWeights(dir.file("one/final.pwclo")), b = nn::loadWeights(dir.file("two/final.pwclo"));
  nn::PwcloNet init = nn::loadWeights(dir.file("init.pwclo"));
  const auto pa = a->named_parameters(), pb = b->named_parameters(), p0 = init->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  double diff2 = 0.0, moved2 = 0.0, worst = 0.0;
  for (const auto& p : pa) {
    const torch::Tensor& q = pb[p.key()];
    ASSERT_TRUE(p.value().sizes() == q.sizes()) << p.key();
    diff2 += (p.value() - q).pow(2).sum().item<double>();
    moved2 += (p.value() - p0[p.key()]).pow(2).sum().item<double>();
    worst = std::max(worst, (p.value() - q).abs().max().item<double>());
  }
  const double ratio = std::sqrt(diff2 / moved2);
  std::printf(
      "[ measured ] two ranks vs one process after 4 steps: |difference| / |training's move| %.2e (max entry "
      "%.2e, move %.2e)\n",
      ratio, worst, std::sqrt(moved2));
  EXPECT_LT(ratio, 0.3);
}
