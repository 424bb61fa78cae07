// VTK output and checkpoint/restart (label quick).
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "lbmcore/errors.hpp"
#include "lbmcore/vtk_writer.hpp"
#include "test_helpers.hpp"

using namespace lbmtest;

namespace {
std::string tmp_path(const std::string& name) {
  return ::testing::TempDir() + "lbmcore_" + std::to_string(::getpid()) + "_" + name;
}

lbm::SolverConfig cylinder_channel() {
  auto c = channel(40, 20, lbm::Operator::kMrt, 0.56);
  c.collision.les = true;
  c.boundary[0].type = lbm::BoundaryType::kVelocity;
  c.boundary[0].ux = 0.03;
  c.boundary[1].type = lbm::BoundaryType::kPressure;
  c.per_cell_force = true;
  return c;
}
}  // namespace

TEST(Vti, RoundTripOfFields) {
  lbm::Solver s(cylinder_channel());
  s.add_solid_disc(10.0, 10.0, 3.0, 0);
  s.run(30);
  const std::string path = tmp_path("f.vti");
  lbm::write_vti(path, s);
  std::vector<double> rho, ux, uy;
  s.fields(rho, ux, uy);
  int nx, ny, nc;
  const auto d = lbm::read_vti_array(path, "density", &nx, &ny, &nc);
  EXPECT_EQ(nx, 40);
  EXPECT_EQ(ny, 20);
  EXPECT_EQ(nc, 1);
  ASSERT_EQ(d.size(), rho.size());
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_EQ(d[k], rho[k]);
  const auto v = lbm::read_vti_array(path, "velocity", &nx, &ny, &nc);
  EXPECT_EQ(nc, 3);
  ASSERT_EQ(v.size(), 3 * ux.size());
  for (std::size_t k = 0; k < ux.size(); ++k) {
    EXPECT_EQ(v[3 * k], ux[k]);
    EXPECT_EQ(v[3 * k + 1], uy[k]);
  }
  const auto w = lbm::read_vti_array(path, "vorticity", &nx, &ny, &nc);
  const auto ref = s.vorticity(ux, uy);
  for (std::size_t k = 0; k < w.size(); ++k) EXPECT_EQ(w[k], ref[k]);
  const auto solid = lbm::read_vti_array(path, "solid", &nx, &ny, &nc);
  EXPECT_EQ(solid[10 * 40 + 10], 1.0);
  EXPECT_EQ(solid[0], 0.0);
  EXPECT_THROW(lbm::read_vti_array(path, "nonexistent", &nx, &ny, &nc), lbm::IoError);
  std::remove(path.c_str());
  EXPECT_THROW(lbm::write_vti("/nonexistent-dir/x.vti", s), lbm::IoError);
}

TEST(Checkpoint, RestartContinuesBitIdentically) {
  lbm::Solver a(cylinder_channel());
  a.add_solid_disc(12.3, 9.7, 3.4, 0, true);
  for (std::size_t k = 0; k < a.cell_force_x().size(); ++k) a.cell_force_x()[k] = 1e-7 * (k % 7);
  a.run(40);
  const std::string path = tmp_path("ck.bin");
  a.save_checkpoint(path);
  a.run(60);
  lbm::Solver b = lbm::Solver::load_checkpoint(path);
  EXPECT_EQ(b.step_count(), 40);
  b.run(60);
  EXPECT_EQ(b.step_count(), 100);
  for (int q = 0; q < 9; ++q)
    for (int j = 0; j < a.ny(); ++j)
      for (int i = 0; i < a.nx(); ++i)
        ASSERT_EQ(a.population(q, i, j), b.population(q, i, j)) << q << " " << i << " " << j;
  EXPECT_EQ(a.obstacle_force(0)[0], b.obstacle_force(0)[0]);
  // A truncated file is refused with the path in the message.
  {
    std::ifstream in(path, std::ios::binary);
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(all.data(), static_cast<std::streamsize>(all.size() / 2));
  }
  try {
    lbm::Solver::load_checkpoint(path);
    FAIL();
  } catch (const lbm::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::remove(path.c_str());
}
