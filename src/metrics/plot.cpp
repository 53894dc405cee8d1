// Figures as the devkit draws them (plotPathPlot: x-z with equal axes; plotErrorPlots: error vs
// path length), plus the per-frame errors along the trajectory. Data and scripts are plain files
// next to the PNGs, so a figure can be restyled and rerun with `gnuplot NAME.gp`.
#include "pcl_pwclo/metrics/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/logging.h"
#include "pcl_pwclo/util/progress.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

// A gnuplot single-quoted string: '' stands for one quote.
std::string gpString(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

// A POSIX shell single-quoted word.
std::string shellWord(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void writeText(const std::string& path, const std::string& text) {
  writeFileAtomic(path, [&](std::ostream& o) { o << text; });
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A figure: its script, the PNG it renders (to PNG.tmp first) and the data files it reads.
struct Figure {
  std::string name;               // "traj_07"
  std::string script;             // gnuplot commands after the terminal/output lines
  std::string size = "1100,450";  // pixels, "W,H", of its pngcairo terminal
};

class PlotWriter {
 public:
  // An absolute folder: gnuplot runs in it (cd), and the log and PNG paths must still name the
  // same files when --out is relative.
  PlotWriter(const std::string& out_dir, const Evaluation& ev)
      : dir_(fs::absolute(fs::path(out_dir) / "plots").lexically_normal().string()), ev_(ev) {}

  std::vector<Figure> figures() {
    std::vector<Figure> figs;
    for (std::size_t k = 0; k < ev_.sequences.size(); ++k) {
      figs.push_back(trajectory(k));
      figs.push_back(errorsVsLength(k));
      figs.push_back(errorsAlongTrajectory(k));
    }
    figs.push_back(errorsVsLength(ev_.sequences.size()));  // pooled over all sequences
    bool timed = false;
    for (const auto& m : ev_.methods) timed = timed || m.timing.has_value();
    if (timed) {
      for (std::size_t k = 0; k < ev_.sequences.size(); ++k) figs.push_back(timePerPair(k));
    }
    return figs;
  }
  const std::string& dir() const { return dir_; }

 private:
  // Writes plots/data/NAME and returns the path the scripts use: relative to plots/, so that the
  // output folder can be moved and a figure still redrawn with `cd plots && gnuplot NAME.gp`.
  std::string data(const std::string& name, const std::string& text) {
    writeText((fs::path(dir_) / "data" / name).string(), text);
    return "data/" + name;
  }

  // A method's legend entry and its colour: the same in every figure, never the ground truth's
  // black (gnuplot's own cycle reaches black at the 8th line).
  std::string legend(std::size_t m) const {
    static const char* const kColours[] = {"#9400d3", "#009e73", "#56b4e9", "#e69f00", "#f0e442", "#0072b2",
                                           "#e51e10", "#a0522d", "#ff69b4", "#808000", "#00ced1", "#8a8a8a"};
    return std::string("lc rgb '") + kColours[m % (sizeof kColours / sizeof *kColours)] + "' title " +
           gpString(ev_.methods[m].name);
  }

  // The x-z view of every trajectory of sequence k: one square window, equal scale on both axes
  // (as the devkit's computeRoi), its side the larger extent + 10 % and never below kMinSpanM, so
  // that a straight route is a line in a window metres wide, not one stretched over centimetres.
  std::string trajectoryWindow(std::size_t k) const {
    constexpr double kMinSpanM = 10.0;
    Eigen::AlignedBox2d box;
    for (const Vec3& p : ev_.methods.front().sequences[k].gt_positions) box.extend(Eigen::Vector2d(p.x(), p.z()));
    for (const auto& m : ev_.methods)
      for (const Vec3& p : m.sequences[k].result_positions) box.extend(Eigen::Vector2d(p.x(), p.z()));
    const double span = std::max(1.1 * box.sizes().maxCoeff(), kMinSpanM);
    const Eigen::Vector2d c = box.center();
    return "set xrange [" + num(c.x() - span / 2) + ":" + num(c.x() + span / 2) + "]\nset yrange [" +
           num(c.y() - span / 2) + ":" + num(c.y() + span / 2) + "]\n";
  }

  Figure trajectory(std::size_t k) {
    const std::string& seq = ev_.sequences[k];
    std::ostringstream gt, s;
    for (const Vec3& p : ev_.methods.front().sequences[k].gt_positions) gt << num(p.x()) << ' ' << num(p.z()) << '\n';
    // Equal spans and scales, so both axes get the same ticks; "%g" keeps the labels short.
    s << "set size ratio -1\n"
      << trajectoryWindow(k) << "set format x '%g'\nset format y '%g'\nset grid\n"
      << "set xlabel 'x [m]'\nset ylabel 'z [m]'\nset key outside bottom center horizontal height 1\n"
      << "set title " << gpString("Sequence " + seq + ": trajectories, top-down (x-z, camera frame)") << "\n"
      << "plot " << gpString(data("traj_" + seq + "_gt.dat", gt.str()))
      << " using 1:2 with lines lw 2 lc rgb 'black' title 'Ground truth'";
    for (std::size_t m = 0; m < ev_.methods.size(); ++m) {
      std::ostringstream d;
      for (const Vec3& p : ev_.methods[m].sequences[k].result_positions) d << num(p.x()) << ' ' << num(p.z()) << '\n';
      s << ", \\\n  " << gpString(data("traj_" + seq + "_m" + std::to_string(m) + ".dat", d.str()))
        << " using 1:2 with lines lw 1.5 " << legend(m);
    }
    s << ", \\\n  " << gpString(data("traj_" + seq + "_gt.dat", gt.str()))
      << " every ::0::0 using 1:2 with points pt 4 ps 2 lw 2 lc rgb 'black' title 'Start'\n";
    return {"traj_" + seq, s.str(), "900,900"};  // square: equal scales
  }

  // The x range of the length plots: every configured length, 5 % of their span (10 % of a
  // single length) beyond the first and the last, the same in every figure.
  std::string lengthWindow() const {
    const auto [lo, hi] = std::minmax_element(ev_.options.lengths_m.begin(), ev_.options.lengths_m.end());
    const double pad = *hi > *lo ? 0.05 * (*hi - *lo) : 0.1 * *hi;
    return "set xrange [" + num(*lo - pad) + ":" + num(*hi + pad) + "]\n";
  }

  // k == sequences.size(): the pooled per-length means over all sequences.
  Figure errorsVsLength(std::size_t k) {
    const bool pooled = k == ev_.sequences.size();
    const std::string tag = pooled ? "all" : ev_.sequences[k];
    std::vector<std::string> files;
    for (std::size_t m = 0; m < ev_.methods.size(); ++m) {
      const auto& per_length = pooled ? ev_.methods[m].pooled_per_length : ev_.methods[m].sequences[k].per_length;
      std::ostringstream d;
      for (std::size_t l = 0; l < per_length.size(); ++l) {
        if (!per_length[l].hasValue()) continue;  // fewer than 3 records (as the devkit's plots)
        d << num(ev_.options.lengths_m[l]) << ' ' << num(per_length[l].t_rel_pct) << ' '
          << num(per_length[l].r_rel_deg_per_100m) << '\n';
      }
      files.push_back(data("length_" + tag + "_m" + std::to_string(m) + ".dat", d.str()));
    }
    std::ostringstream s;
    // Two lines: the lengths' description is long and would run off a one-line title.
    const std::string title =
        gpString((pooled ? "All sequences (pooled)" : "Sequence " + tag) + ": error vs segment length") + ".\"\\n\"." +
        gpString("(" + ev_.options.describeLengths() + ")");
    s << "set multiplot layout 1,2 title " << title << "\n"
      << "set xlabel 'Segment length [m]'\nset yrange [0:*]\nset grid\n"
      // room for the two-line title: without it the title touches the top tick labels
      << "set tmargin 3.5\n"
      // below the axes, never over a curve; the points inside the frame
      << "set key outside bottom center horizontal height 1\nset offsets 0, 0, graph 0.05, 0\n"
      << lengthWindow();
    for (int col = 2; col <= 3; ++col) {
      s << "set ylabel " << (col == 2 ? "'Translation error [%]'" : "'Rotation error [deg/100 m]'") << "\nplot ";
      for (std::size_t m = 0; m < files.size(); ++m) {
        s << (m ? ", \\\n  " : "") << gpString(files[m]) << " using 1:" << col << " with linespoints pt 7 "
          << legend(m);
      }
      s << "\n";
    }
    s << "unset multiplot\n";
    return {"length_" + tag, s.str(), "1100,540"};  // taller: the two-line title above the pair
  }

  Figure errorsAlongTrajectory(std::size_t k) {
    const std::string& seq = ev_.sequences[k];
    std::vector<std::string> files;
    for (std::size_t m = 0; m < ev_.methods.size(); ++m) {
      std::ostringstream d;
      for (const FrameError& f : ev_.methods[m].sequences[k].frame_errors) {
        d << num(f.distance_m) << ' ' << num(f.position_error_m) << ' ' << num(f.relative_t_m) << ' '
          << num(f.relative_r_deg) << '\n';
      }
      files.push_back(data("frames_" + seq + "_m" + std::to_string(m) + ".dat", d.str()));
    }
    const char* labels[3] = {"'Aligned position error [m]'", "'Frame-to-frame translation error [m]'",
                             "'Frame-to-frame rotation error [deg]'"};
    std::ostringstream s;
    s << "set multiplot layout 3,1 title " << gpString("Sequence " + seq + ": errors along the trajectory") << "\n"
      << "set xlabel 'Distance along the ground truth [m]'\nset grid\nset yrange [0:*]\n"
      // the key beside the axes, never over a curve; one left margin, so the three x axes align
      << "set key outside right top vertical\nset lmargin 12\n";
    for (int col = 2; col <= 4; ++col) {
      s << "set ylabel " << labels[col - 2] << "\nplot ";
      for (std::size_t m = 0; m < files.size(); ++m) {
        s << (m ? ", \\\n  " : "") << gpString(files[m]) << " using 1:" << col << " with lines " << legend(m);
      }
      s << "\n";
    }
    s << "unset multiplot\n";
    return {"frames_" + seq, s.str(), "1000,1000"};  // three plots stacked
  }

  // The time of every frame pair along the sequence, one line per method with timings (log scale:
  // the methods differ by orders of magnitude, and the tail is what this figure is for).
  Figure timePerPair(std::size_t k) {
    const std::string& seq = ev_.sequences[k];
    std::ostringstream s;
    s << "set title " << gpString("Sequence " + seq + ": time per frame pair") << "\n"
      << "set xlabel 'Frame'\nset ylabel 'Time per pair [ms] (log scale)'\nset logscale y\nset grid\n"
      << "set key outside bottom center horizontal height 1\nplot ";
    bool first = true;
    for (std::size_t m = 0; m < ev_.methods.size(); ++m) {
      if (!ev_.methods[m].timing) continue;
      std::ostringstream d;
      const std::vector<double>& ms = ev_.methods[m].timing->sequences[k].pair_ms;
      for (std::size_t j = 0; j < ms.size(); ++j) d << j + 1 << ' ' << num(std::max(ms[j], 1e-3)) << '\n';
      s << (first ? "" : ", \\\n  ") << gpString(data("time_" + seq + "_m" + std::to_string(m) + ".dat", d.str()))
        << " using 1:2 with lines lw 1.5 " << legend(m);
      first = false;
    }
    s << "\n";
    return {"time_" + seq, s.str()};
  }

  std::string dir_;
  const Evaluation& ev_;
};

}  // namespace

bool gnuplotAvailable() {
  return std::system("gnuplot --version > /dev/null 2>&1") == 0;
}

std::vector<std::string> writePlots(const std::string& out_dir, const Evaluation& ev) {
  PlotWriter writer(out_dir, ev);
  const std::vector<Figure> figures = writer.figures();
  const bool have_gnuplot = gnuplotAvailable();
  std::vector<std::string> pngs;
  Progress progress("plots", have_gnuplot ? figures.size() : 0, "figures", have_gnuplot);
  for (const Figure& f : figures) {
    const std::string png = (fs::path(writer.dir()) / (f.name + ".png")).string();
    const std::string script = (fs::path(writer.dir()) / (f.name + ".gp")).string();
    // The saved script renders NAME.png; the run below renders NAME.png.tmp and renames it. Both
    // run in plots/ (the paths inside are relative to it).
    auto header = [&](const std::string& output) {
      return "set terminal pngcairo size " + f.size + " noenhanced\nset output " + gpString(output) + "\n";
    };
    writeText(script, header(f.name + ".png") + f.script);
    if (!have_gnuplot) continue;
    const std::string tmp_script = script + ".tmp", tmp_png = png + ".tmp";
    writeText(tmp_script, header(f.name + ".png.tmp") + f.script);
    const std::string log = script + ".log";
    const int rc = std::system(("cd " + shellWord(writer.dir()) + " && gnuplot " + shellWord(f.name + ".gp.tmp") +
                                " > " + shellWord(log) + " 2>&1")
                                   .c_str());
    std::error_code ec;
    fs::remove(tmp_script, ec);
    if (rc != 0 || !fs::exists(tmp_png, ec)) {
      fs::remove(tmp_png, ec);
      warn(script + ": gnuplot failed (see " + log + "); this figure is skipped, the tables are written");
      continue;
    }
    fs::remove(log, ec);
    fs::rename(tmp_png, png, ec);
    if (ec) throw Error(png + ": cannot rename the rendered plot into place (" + ec.message() + ")");
    pngs.push_back(png);
    progress.advance();
  }
  progress.finish();
  if (!have_gnuplot) {
    warn(
        "gnuplot not found on PATH: no PNG plots were made (install it: apt-get install "
        "gnuplot-nox); the tables, CSV and JSON are written, and the plot data and scripts are in " +
        writer.dir() + " (run `gnuplot NAME.gp` there later)");
  }
  return pngs;
}

}  // namespace pcl_pwclo
