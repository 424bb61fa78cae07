#include "lbmcore/vtk_writer.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "lbmcore/errors.hpp"
#include "lbmcore/solver.hpp"
#include "lbmcore/units.hpp"

namespace runout::lbm {
namespace {

struct Array {
  std::string name;
  int components;
  std::vector<double> data;
};

bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

}  // namespace

void write_vti(const std::string& path, const Solver& s, const Units* units) {
  const int nx = s.nx(), ny = s.ny();
  const std::size_t n = static_cast<std::size_t>(nx) * ny;
  std::vector<double> rho, ux, uy;
  s.fields(rho, ux, uy);
  std::vector<double> w = s.vorticity(ux, uy);
  const double vel = units ? units->dx() / units->dt() : 1.0;
  const double inv_t = units ? 1.0 / units->dt() : 1.0;
  std::vector<Array> arrays;
  arrays.push_back({"density", 1, rho});
  Array p{"pressure", 1, std::vector<double>(n)};
  Array v{"velocity", 3, std::vector<double>(3 * n, 0.0)};
  Array solid{"solid", 1, std::vector<double>(n, 0.0)};
  for (std::size_t k = 0; k < n; ++k) {
    p.data[k] = units ? units->pressure_to_physical(rho[k]) : (rho[k] - 1.0) / 3.0;
    v.data[3 * k] = ux[k] * vel;
    v.data[3 * k + 1] = uy[k] * vel;
    w[k] *= inv_t;
    solid.data[k] =
        s.is_covered(static_cast<int>(k % nx), static_cast<int>(k / nx)) ? 1.0 : 0.0;  // ibb discs too
  }
  arrays.push_back(std::move(p));
  arrays.push_back(std::move(v));
  arrays.push_back({"vorticity", 1, std::move(w)});
  arrays.push_back(std::move(solid));

  const double h = units ? units->dx() : 1.0;
  std::ostringstream xml;
  xml << std::setprecision(17);
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\""
      << (little_endian() ? "LittleEndian" : "BigEndian") << "\" header_type=\"UInt64\">\n"
      << "  <ImageData WholeExtent=\"0 " << nx - 1 << " 0 " << ny - 1 << " 0 0\" Origin=\"" << 0.5 * h << " "
      << 0.5 * h << " 0\" Spacing=\"" << h << " " << h << " " << h << "\">\n"
      << "    <Piece Extent=\"0 " << nx - 1 << " 0 " << ny - 1 << " 0 0\">\n"
      << "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n";
  std::uint64_t offset = 0;
  for (const Array& a : arrays) {
    xml << "        <DataArray type=\"Float64\" Name=\"" << a.name << "\" NumberOfComponents=\""
        << a.components << "\" format=\"appended\" offset=\"" << offset << "\"/>\n";
    offset += sizeof(std::uint64_t) + a.data.size() * sizeof(double);
  }
  xml << "      </PointData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("write_vti: cannot open '" + path + "' for writing");
  const std::string head = xml.str();
  out.write(head.data(), static_cast<std::streamsize>(head.size()));
  for (const Array& a : arrays) {
    const std::uint64_t bytes = a.data.size() * sizeof(double);
    out.write(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    out.write(reinterpret_cast<const char*>(a.data.data()), static_cast<std::streamsize>(bytes));
  }
  out << "\n  </AppendedData>\n</VTKFile>\n";
  out.flush();
  if (!out) throw IoError("write_vti: writing '" + path + "' failed");
}

std::vector<double> read_vti_array(const std::string& path, const std::string& name, int* nx, int* ny,
                                   int* components) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("read_vti_array: cannot open '" + path + "'");
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto attr = [&](std::size_t from, const std::string& key) {
    const std::size_t a = all.find(key + "=\"", from);
    if (a == std::string::npos) throw IoError("read_vti_array: '" + path + "' lacks attribute " + key);
    const std::size_t b = a + key.size() + 2;
    return all.substr(b, all.find('"', b) - b);
  };
  {
    std::istringstream ext(attr(0, "WholeExtent"));
    int x0, x1, y0, y1;
    ext >> x0 >> x1 >> y0 >> y1;
    *nx = x1 - x0 + 1;
    *ny = y1 - y0 + 1;
  }
  const std::size_t da = all.find("Name=\"" + name + "\"");
  if (da == std::string::npos) throw IoError("read_vti_array: '" + path + "' has no array '" + name + "'");
  const std::size_t tag = all.rfind("<DataArray", da);
  *components = std::stoi(attr(tag, "NumberOfComponents"));
  const std::uint64_t offset = std::stoull(attr(tag, "offset"));
  const std::size_t data0 = all.find('_', all.find("<AppendedData")) + 1;
  std::uint64_t bytes = 0;
  if (data0 + offset + sizeof bytes > all.size())
    throw IoError("read_vti_array: '" + path + "' is truncated");
  std::memcpy(&bytes, all.data() + data0 + offset, sizeof bytes);
  if (data0 + offset + sizeof bytes + bytes > all.size())
    throw IoError("read_vti_array: '" + path + "' is truncated");
  std::vector<double> v(bytes / sizeof(double));
  std::memcpy(v.data(), all.data() + data0 + offset + sizeof bytes, bytes);
  return v;
}

}  // namespace runout::lbm
