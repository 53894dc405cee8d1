// The embedding mask at work (paper Fig. 7): writes the sampled source points of a pair with their
// mask weights as a PCD (weight in the intensity field) and a top-down PNG coloured by weight.
//   show_mask SOURCE TARGET OUT_PREFIX [MODEL]   -> OUT_PREFIX.pcd, OUT_PREFIX.png (with gnuplot)
#include <pcl/io/pcd_io.h>

#include <cstdlib>
#include <fstream>
#include <iostream>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: show_mask SOURCE TARGET OUT_PREFIX [MODEL]\n";
    return 2;
  }
  try {
    pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    if (argc > 4) reg.setModelPath(argv[4]);
    reg.setInputSource(pcl_pwclo::loadCloudXYZ(argv[1]));
    reg.setInputTarget(pcl_pwclo::loadCloudXYZ(argv[2]));
    Cloud aligned;
    reg.align(aligned);
    const auto mask = reg.getEmbeddingMask();
    const std::string prefix = argv[3];
    pcl::io::savePCDFileBinary(prefix + ".pcd", *mask);
    {
      std::ofstream dat(prefix + ".dat");
      for (const auto& p : *mask) dat << p.x << ' ' << p.y << ' ' << p.intensity * double(mask->size()) << '\n';
    }
    const std::string gp = "set terminal pngcairo size 900,900; set output '" + prefix +
                           ".png'; set size ratio -1; "
                           "set xlabel 'x (m, forward)'; set ylabel 'y (m, left)'; set cblabel 'mask weight x N'; "
                           "set palette rgbformulae 33,13,10; plot '" +
                           prefix + ".dat' using 1:2:3 with points pt 7 ps 0.5 palette notitle";
    const bool png = std::system(("gnuplot -e \"" + gp + "\" 2>/dev/null").c_str()) == 0;
    std::cout << mask->size() << " points with mask weights -> " << prefix << ".pcd"
              << (png ? ", " + prefix + ".png" : " (no gnuplot: no PNG)") << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "show_mask: " << e.what() << std::endl;
    return 1;
  }
}
