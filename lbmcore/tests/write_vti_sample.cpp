// Test helper (not a CLI): writes a .vti of a known state plus probe values, for check_vti_with_vtk.py, which
// reads the file with VTK's own vtkXMLImageDataReader.
#include <cstdio>
#include <fstream>
#include <iomanip>

#include "lbmcore/solver.hpp"
#include "lbmcore/vtk_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT.vti PROBES.txt\n", argv[0]);
    return 2;
  }
  namespace lbm = runout::lbm;
  lbm::SolverConfig c;
  c.nx = 37;
  c.ny = 23;
  c.boundary[2].type = lbm::BoundaryType::kWall;
  c.boundary[3].type = lbm::BoundaryType::kWall;
  lbm::Solver s(c);
  s.init_equilibrium([](int i, int j) {
    return lbm::CellMoments{1.0 + 1e-3 * i, 0.01 * std::sin(0.3 * j), -0.02 * std::cos(0.2 * i)};
  });
  s.add_solid_disc(10.2, 11.7, 3.1, 0);
  s.run(5);
  lbm::write_vti(argv[1], s);
  std::vector<double> rho, ux, uy;
  s.fields(rho, ux, uy);
  const auto w = s.vorticity(ux, uy);
  std::ofstream out(argv[2]);
  out << std::setprecision(17) << c.nx << " " << c.ny << "\n";
  for (const int k : {0, 5, 100, 433, 850}) {
    out << k << " " << rho[k] << " " << ux[k] << " " << uy[k] << " " << w[k] << " "
        << (s.is_solid(k % c.nx, k / c.nx) ? 1 : 0) << "\n";
  }
  return out ? 0 : 1;
}
