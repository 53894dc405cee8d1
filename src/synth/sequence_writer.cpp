#include "pcl_pwclo/synth/sequence_writer.h"
#include "synth/world.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/progress.h"

namespace pcl_pwclo::synth {
namespace fs = std::filesystem;
namespace {

std::string frameName(std::size_t i, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu%s", i, ext);
  return name;
}

void checkSequenceName(const std::string& seq) {
  bool ok = !seq.empty() && seq != "." && seq != "..";
  for (char c : seq) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  if (!ok) throw Error("sequence '" + seq + "': use a folder name of letters, digits, '_' or '-' (KITTI: 00..21)");
}

const char* boolText(bool b) {
  return b ? "true" : "false";
}

}  // namespace

std::string describeWorld(const World& world, const std::string& sequence) {
  const WorldOptions& o = world.options();
  const SensorConfig& s = o.sensor;
  std::ostringstream out;
  char buf[64];
  const auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  out << "# pwclo_synth: the parameters of this sequence (the same ones give byte-identical files)\n";
  out << "generator = pwclo_synth 1\n";
  out << "sequence = " << sequence << "\n";
  out << "seed = " << o.seed << "\n";
  out << "preset = " << o.preset << "\n";
  out << "frames = " << world.frames() << "\n";
  out << "trajectory = " << (o.trajectory_file.empty() ? "(planned from the preset)" : o.trajectory_file) << "\n";
  out << "trajectory_start = " << o.trajectory_start << "\n";
  out << "moving_objects = " << boolText(o.moving_objects) << "\n";
  out << "traffic_scale = " << num(o.traffic_scale) << "\n";
  if (o.vibration_deg > 0.0) out << "vibration_deg = " << num(o.vibration_deg) << "\n";  // absent: 0
  out << "rolling_shutter = " << boolText(s.rolling_shutter) << "\n";
  if (s.rolling_shutter_raw) out << "rolling_shutter_raw = true\n";  // absent: compensated
  out << "sensor = " << s.model << "\n";
  out << "beam_layout = "
      << (!s.elevations_deg.empty()          ? "table"
          : s.layout == BeamLayout::TwoBlock ? "two-block"
                                             : "uniform")
      << "\n";
  out << "beams = " << world.sensor().beams() << "\n";
  out << "beam_jitter_deg = " << num(s.jitter_deg) << "\n";
  out << "azimuth_steps = " << s.azimuth_steps << "\n";
  out << "range_m = " << num(s.min_range_m) << " " << num(s.max_range_m) << "\n";
  out << "dark_range_m = " << num(s.dark_range_m) << "\n";
  out << "range_noise_m = " << num(s.range_noise_m) << "\n";
  out << "dropout = " << num(s.dropout) << "\n";
  out << "sensor_height_m = " << num(s.height_m) << "\n";
  out << "mount_pitch_deg = " << num(s.mount_pitch_deg) << "\n";
  if (s.mount_yaw_deg != 0.0) out << "mount_yaw_deg = " << num(s.mount_yaw_deg) << "\n";     // absent: 0
  if (s.mount_roll_deg != 0.0) out << "mount_roll_deg = " << num(s.mount_roll_deg) << "\n";  // absent: 0
  out << "period_s = " << num(s.period_s) << "\n";
  out << "path_length_m = " << num(pathLength(world.lidarPoses())) << "\n";
  out << "bodies_static = " << world.scene().bodies().size() - world.scene().movingBodies().size() << "\n";
  out << "bodies_moving = " << world.scene().movingBodies().size() << "\n";
  out << "labels = uint32 per point, in the order of the .bin: 0 static, 1 ground, 100+k moving object k "
         "(the same k in every frame)\n";
  out << "elevations_deg =";
  for (double e : world.sensor().elevations()) out << ' ' << num(e * 180.0 / 3.14159265358979323846);
  out << "\n";
  return out.str();
}

namespace {

/// Refuses to replace an existing sequence (its folder or its pose file) without --overwrite.
void checkTargetFree(const SequenceOptions& options, const fs::path& seq_dir, const fs::path& pose_file) {
  std::error_code ec;
  if (!options.overwrite && (fs::exists(seq_dir, ec) || fs::exists(pose_file, ec))) {
    throw Error((fs::exists(seq_dir, ec) ? seq_dir : pose_file).string() +
                ": already exists; pass --overwrite to replace it, or choose another --sequence or --out");
  }
}

/// Creates the hidden folder the sequence is written into before it moves into place (and the
/// root's poses folder).
fs::path makeStaging(const SequenceOptions& options, const fs::path& root) {
  std::error_code ec;
  const fs::path staging = root / "sequences" / ("." + options.sequence + ".partial-" + std::to_string(::getpid()));
  fs::create_directories(staging / "velodyne", ec);
  if (!ec) fs::create_directories(staging / "labels", ec);
  if (!ec) fs::create_directories(root / "poses", ec);
  if (ec) {
    fs::remove_all(staging, ec);
    throw Error(options.root + ": cannot write into the dataset root (" + ec.message() +
                "); choose a writable folder with --out");
  }
  return staging;
}

/// Scans every frame and writes its .bin and .label into `staging`, on `options.threads`
/// threads (0: all cores); the first failure stops them and is rethrown. Returns the points.
std::size_t writeScans(const World& world, const fs::path& staging, const SequenceOptions& options,
                       Progress& progress) {
  const std::size_t n = world.frames();
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads =
      std::min<std::size_t>(n, options.threads > 0 ? static_cast<std::size_t>(options.threads) : hw);
  std::atomic<std::size_t> next{0}, points{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&] {
    while (!failed) {
      const std::size_t i = next++;
      if (i >= n) return;
      try {
        const ScanOutput out = world.scan(i);
        writeVelodyneBin((staging / "velodyne" / frameName(i, ".bin")).string(), out.scan);
        writeLabels((staging / "labels" / frameName(i, ".label")).string(), out.labels);
        points += out.labels.size();
        progress.advance();
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return points;
}

/// Writes the sequence's calib.txt, times.txt, synth.txt and its poses into `staging`; returns
/// the staged pose file.
std::string writeSequenceFiles(const World& world, const fs::path& staging, const std::string& sequence) {
  writeCalibration((staging / "calib.txt").string(), kittiSequence00Calibration());
  const std::size_t n = world.frames();
  std::vector<double> times;
  for (std::size_t i = 0; i < n; ++i) times.push_back(static_cast<double>(i) * world.options().sensor.period_s);
  writeTimes((staging / "times.txt").string(), times);
  const std::string text = describeWorld(world, sequence);
  writeFileAtomic((staging / "synth.txt").string(), [&](std::ostream& out) { out << text; });
  const std::string staged_poses = (staging / "poses.txt").string();
  writePosesKitti(staged_poses, world.cameraPoses());
  return staged_poses;
}

/// Moves the finished sequence into place: the poses to `pose_file`, the staging folder to
/// `seq_dir` (replacing both with `overwrite`).
void moveIntoPlace(const fs::path& staging, const std::string& staged_poses, const fs::path& seq_dir,
                   const fs::path& pose_file, bool overwrite) {
  std::error_code ec;
  if (overwrite) {
    fs::remove_all(seq_dir, ec);
    fs::remove(pose_file, ec);
  }
  fs::rename(staged_poses, pose_file, ec);
  if (!ec) {
    fs::rename(staging, seq_dir, ec);
    if (ec) fs::remove(pose_file);
  }
  if (ec) throw Error(seq_dir.string() + ": cannot move the finished sequence into place (" + ec.message() + ")");
}

}  // namespace

SequenceSummary writeSyntheticSequence(const SequenceOptions& options) {
  if (options.root.empty()) throw Error("--out: no dataset root given; name the folder to write into");
  checkSequenceName(options.sequence);
  const fs::path root(options.root);
  const fs::path seq_dir = root / "sequences" / options.sequence;
  const fs::path pose_file = root / "poses" / (options.sequence + ".txt");
  checkTargetFree(options, seq_dir, pose_file);
  // Build the world first: bad options fail before anything is written.
  const World world(options.world);

  const fs::path staging = makeStaging(options, root);
  SequenceSummary summary;
  try {
    const std::size_t n = world.frames();
    Progress progress("pwclo_synth " + options.sequence, n, "frames", options.progress);
    const std::size_t points = writeScans(world, staging, options, progress);
    progress.finish();

    const std::string staged_poses = writeSequenceFiles(world, staging, options.sequence);
    moveIntoPlace(staging, staged_poses, seq_dir, pose_file, options.overwrite);
    summary.frames = n;
    summary.points = points;
    summary.path_length_m = pathLength(world.lidarPoses());
    summary.seconds = progress.elapsedSeconds();
    summary.moving_bodies = world.scene().movingBodies().size();
    summary.static_bodies = world.scene().bodies().size() - summary.moving_bodies;
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
  return summary;
}

}  // namespace pcl_pwclo::synth
