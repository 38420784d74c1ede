#include "mesh.hpp"

#include "joint_set_mesh.hpp"

#include <fmt/format.h>
#include <gmsh.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <mutex>
#include <new>
#include <system_error>
#include <thread>
#include <unordered_map>

namespace fdemcl {

int Mesh::region_index(const std::string& name) const {
  const auto it = std::find(regions.begin(), regions.end(), name);
  return it == regions.end() ? -1 : static_cast<int>(it - regions.begin());
}

namespace {

// gmsh is a process-wide singleton: initialise for one load and always finalise.
struct GmshSession {
  explicit GmshSession(const Scene& scene) : scene_(scene) {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    if (scene.mesh.size) gmsh::option::setNumber("Mesh.MeshSizeMax", *scene.mesh.size);
  }
  ~GmshSession() { gmsh::finalize(); }

  // Opens the mesh file; a .geo sees mesh.size as `size` and mesh.parameters as numbers defined
  // before it is parsed, as gmsh's -setnumber would define them. -setnumber itself leaks: gmsh
  // 4.8 keeps its numbers for the life of the process and restores them at every open, so a
  // later scene in the same process (a test binary loads many) saw an earlier one's. And 4.8 has
  // no parser API, so the numbers are assignments in a small .geo merged just before the file.
  void open(const std::filesystem::path& file) const {
    if (file.extension() != ".geo") {
      gmsh::open(file.string());
      return;
    }
    std::string numbers;
    if (scene_.mesh.size) numbers += fmt::format("size = {:.17g};\n", *scene_.mesh.size);
    for (const auto& [name, value] : scene_.mesh.parameters)
      numbers += fmt::format("{} = {:.17g};\n", name, value);
    const auto defined =
        std::filesystem::temp_directory_path() / fmt::format("fdemcl_numbers_{}.geo", ::getpid());
    if (!numbers.empty()) {
      // removed however the write or the merge ends
      struct RemovedAtExit {
        std::filesystem::path path;
        ~RemovedAtExit() {
          std::error_code ignored;
          std::filesystem::remove(path, ignored);
        }
      } numbers_file{defined};
      std::FILE* f = std::fopen(defined.c_str(), "w");
      const bool written = f && std::fputs(numbers.c_str(), f) >= 0;
      if (!(f && std::fclose(f) == 0) || !written)
        throw std::string("cannot write " + defined.string());
      gmsh::merge(defined.string());
    }
    gmsh::merge(file.string());
  }

private:
  const Scene& scene_;
};

std::string physical_name(int dim, int tag) {
  std::string name;
  gmsh::model::getPhysicalName(dim, tag, name);
  return name.empty() ? fmt::format("{}", tag) : name;
}

// Element node tags of one type on entity (dim, tag), as a flat list.
std::vector<std::size_t> element_nodes(int dim, int tag, int type) {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, node_tags;
  gmsh::model::mesh::getElements(types, element_tags, node_tags, dim, tag);
  for (std::size_t i = 0; i < types.size(); ++i)
    if (types[i] == type) return node_tags[i];
  return {};
}

// gmsh 4.8 meshes inside an OpenMP region and throws its errors (a negative mesh size, say) from
// there, where no caller can catch them: the C++ runtime calls std::terminate. While gmsh
// meshes, terminate reports the error as bad input (exit code 2, as main does for InputError);
// nothing has been written yet.
std::string meshing; // "SCENE: mesh.file: gmsh cannot mesh FILE"

[[noreturn]] void report_meshing_error() {
  std::string why = "no reason given";
  try {
    if (const auto e = std::current_exception()) std::rethrow_exception(e);
  } catch (const std::string& s) { // gmsh 4.8 throws std::string
    why = s;
  } catch (const std::bad_alloc&) {
    why = "out of memory (a smaller mesh: a larger mesh.size?)";
  } catch (const std::exception& e) {
    why = e.what();
  } catch (...) {
  }
  std::fprintf(stderr, "fdemcl: error: %s: %s\n", meshing.c_str(), why.c_str());
  std::_Exit(2);
}

struct MeshingErrorsReported {
  explicit MeshingErrorsReported(std::string what)
      : previous(std::set_terminate(report_meshing_error)) {
    meshing = std::move(what);
  }
  ~MeshingErrorsReported() { std::set_terminate(previous); }
  std::terminate_handler previous;
};

// A run holds some 16 KiB per triangle on the host (measured on cases/jointed_blast, a joint on
// every edge: 14 KB a triangle between 10,800 and 19,900 triangles), so this machine's memory
// bounds the mesh it can run.
constexpr double bytes_per_triangle = 16384.0;

double physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

std::string limit_text(const Scene& scene) {
  if (scene.mesh.max_triangles) return fmt::format("mesh.max_triangles = {}", max_triangles(scene));
  return fmt::format("mesh.max_triangles = {} (the default: this machine's {:.3g} GiB at 16 KiB a "
                     "triangle)",
                     max_triangles(scene), physical_memory() / (1024.0 * 1024.0 * 1024.0));
}

// A geometry too large for the limit would mesh for hours and then abort: refused before
// meshing, from the geometry's bounding box (an upper bound of its area) and mesh.size (the
// largest element: a size field may refine, which the count after meshing catches).
void check_mesh_size(const Scene& scene) {
  double x0, y0, z0, x1, y1, z1;
  gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
  const double area = (x1 - x0) * (y1 - y0);
  if (!std::isfinite(area))
    input_error(
        scene.file, "mesh.parameters",
        fmt::format("the geometry spans {:.3g} m x {:.3g} m: its area is not a finite number",
                    x1 - x0, y1 - y0));
  if (!scene.mesh.size) return;
  const double h = *scene.mesh.size, triangles = area / (0.25 * std::sqrt(3.0) * h * h);
  if (triangles > static_cast<double>(max_triangles(scene)))
    input_error(scene.file, "mesh.size",
                fmt::format("{:.3g} m would mesh the {:.3g} m x {:.3g} m geometry into up to "
                            "about {:.2g} triangles, more than {}: use a larger mesh.size, or "
                            "raise mesh.max_triangles",
                            h, x1 - x0, y1 - y0, triangles, limit_text(scene)));
}

// gmsh says nothing while it meshes, for minutes on a large mesh: after a few seconds a line
// every few seconds says it is still at it, and how long it took at the end.
class MeshingProgress {
public:
  MeshingProgress(std::string file, bool quiet) : file_(std::move(file)) {
    if (!quiet) watcher_ = std::thread([this] { watch(); });
  }
  ~MeshingProgress() {
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_one();
    if (watcher_.joinable()) watcher_.join();
    if (reported_) std::fprintf(stderr, "fdemcl: meshed %s in %.0f s\n", file_.c_str(), seconds());
  }
  MeshingProgress(const MeshingProgress&) = delete;
  MeshingProgress& operator=(const MeshingProgress&) = delete;

private:
  void watch() {
    std::unique_lock lock(mutex_);
    for (auto wait = std::chrono::seconds(3); !wake_.wait_for(lock, wait, [this] { return done_; });
         wait = std::chrono::seconds(10)) {
      std::fprintf(stderr, "fdemcl: meshing %s: %.0f s so far\n", file_.c_str(), seconds());
      reported_ = true;
    }
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  std::string file_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false, reported_ = false;
  std::thread watcher_;
};

// Geometry points and nodes of curves outside every physical surface carry no mass: drop them
// and renumber, keeping the order of the rest.
// Position of a point on a Z-order (Morton) curve over a 2^16 x 2^16 grid of the box.
std::uint32_t morton_key(double x, double y, const std::array<double, 4>& box) {
  const auto cell = [](double v, double lo, double hi) {
    const double f = hi > lo ? (v - lo) / (hi - lo) : 0.0;
    return static_cast<std::uint32_t>(std::clamp(f, 0.0, 1.0) * 65535.0);
  };
  const auto spread = [](std::uint32_t v) { // bit k to bit 2 k
    v = (v | (v << 8)) & 0x00ff00ffu;
    v = (v | (v << 4)) & 0x0f0f0f0fu;
    v = (v | (v << 2)) & 0x33333333u;
    return (v | (v << 1)) & 0x55555555u;
  };
  return spread(cell(x, box[0], box[2])) | (spread(cell(y, box[1], box[3])) << 1);
}

// Orders triangles along a Z-order curve of their centroids and numbers the nodes in the order
// the triangles first use them, so that neighbours in space are neighbours in memory: the
// kernels gather node data per element and element data per node, and gmsh's own order (fronts
// for triangles, generation order for nodes) scatters both. Nodes in no triangle are dropped,
// and curve edges that touch them.
void order_for_locality(Mesh& mesh) {
  std::array<double, 4> box{1e300, 1e300, -1e300, -1e300};
  for (const auto& p : mesh.nodes)
    box = {std::min(box[0], p[0]), std::min(box[1], p[1]), std::max(box[2], p[0]),
           std::max(box[3], p[1])};
  std::vector<std::pair<std::uint32_t, int>> order;
  order.reserve(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    double x = 0, y = 0;
    for (int n : tri) {
      x += mesh.nodes[n][0] / 3;
      y += mesh.nodes[n][1] / 3;
    }
    order.push_back({morton_key(x, y, box), static_cast<int>(t)});
  }
  std::sort(order.begin(), order.end());
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> region;
  triangles.reserve(order.size());
  region.reserve(order.size());
  std::vector<int> renumber(mesh.nodes.size(), -1);
  std::vector<std::array<double, 2>> nodes;
  for (const auto& [key, t] : order) {
    auto tri = mesh.triangles[t];
    for (int& n : tri) {
      if (renumber[n] < 0) {
        renumber[n] = static_cast<int>(nodes.size());
        nodes.push_back(mesh.nodes[n]);
      }
      n = renumber[n];
    }
    triangles.push_back(tri);
    region.push_back(mesh.triangle_region[t]);
  }
  mesh.nodes = std::move(nodes);
  mesh.triangles = std::move(triangles);
  mesh.triangle_region = std::move(region);
  for (auto& [name, edges] : mesh.curves) {
    std::vector<std::array<int, 2>> on_body;
    for (const auto& e : edges)
      if (renumber[e[0]] >= 0 && renumber[e[1]] >= 0)
        on_body.push_back({renumber[e[0]], renumber[e[1]]});
    edges = std::move(on_body);
  }
}

Mesh read_current_model(const Scene& scene) {
  const auto where = [&](const std::string& what) {
    input_error(scene.file, "mesh.file", fmt::format("{}: {}", scene.mesh.file.string(), what));
  };
  Mesh mesh;
  std::vector<std::size_t> tags;
  std::vector<double> coords, params;
  gmsh::model::mesh::getNodes(tags, coords, params);
  if (tags.empty()) where("the mesh has no nodes");
  std::unordered_map<std::size_t, int> index;
  mesh.nodes.reserve(tags.size());
  for (std::size_t i = 0; i < tags.size(); ++i) {
    index[tags[i]] = static_cast<int>(i);
    mesh.nodes.push_back({coords[3 * i], coords[3 * i + 1]});
  }
  const auto node = [&](std::size_t tag) { return index.at(tag); };

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  for (const auto& [dim, tag] : groups) {
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    const std::string name = physical_name(dim, tag);
    if (dim == 2) {
      const int region = static_cast<int>(mesh.regions.size());
      mesh.regions.push_back(name);
      for (int e : entities) {
        const auto n = element_nodes(2, e, 2); // 3-node triangles
        if (!element_nodes(2, e, 3).empty())
          where(fmt::format("surface \"{}\" has quadrangles; fdemcl needs triangles (remove "
                            "Recombine)",
                            name));
        for (std::size_t k = 0; k + 2 < n.size(); k += 3) {
          std::array<int, 3> t{node(n[k]), node(n[k + 1]), node(n[k + 2])};
          const auto& a = mesh.nodes[t[0]];
          const auto& b = mesh.nodes[t[1]];
          const auto& c = mesh.nodes[t[2]];
          const double area2 = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
          if (area2 < 0) std::swap(t[1], t[2]);
          mesh.triangles.push_back(t);
          mesh.triangle_region.push_back(region);
        }
      }
    } else if (dim == 1) {
      auto& edges = mesh.curves[name];
      for (int e : entities) {
        const auto n = element_nodes(1, e, 1); // 2-node lines
        for (std::size_t k = 0; k + 1 < n.size(); k += 2)
          edges.push_back({node(n[k]), node(n[k + 1])});
      }
    }
  }
  if (mesh.triangles.empty())
    where("no triangles in any physical surface (name the rock's surface with Physical Surface)");
  order_for_locality(mesh);
  return mesh;
}

} // namespace

long max_triangles(const Scene& scene) {
  if (scene.mesh.max_triangles) return *scene.mesh.max_triangles;
  const double memory = physical_memory();
  return memory > 0.0 ? static_cast<long>(std::min(memory / bytes_per_triangle, 1e9)) : INT_MAX;
}

Mesh load_mesh(const Scene& scene, bool quiet) {
  const auto& file = scene.mesh.file;
  std::error_code error; // a name too long for the file system is bad input too
  if (!std::filesystem::is_regular_file(file, error))
    input_error(scene.file, "mesh.file",
                error && error != std::errc::no_such_file_or_directory
                    ? fmt::format("cannot read {:.200}: {}", file.string(), error.message())
                    : fmt::format("file not found: {}", file.string()));
  const auto ext = file.extension().string();
  if (ext != ".geo" && ext != ".msh")
    input_error(scene.file, "mesh.file",
                fmt::format("expected a .geo or .msh file, got {}", file.string()));
  GmshSession session(scene);
  try {
    session.open(file);
    std::string error;
    gmsh::logger::getLastError(error);
    if (!error.empty()) throw std::string(error);
    if (!scene.joint_sets.empty()) {
      if (ext != ".geo")
        input_error(scene.file, "joint_set.0.region",
                    fmt::format("joint sets need a .geo mesh.file (gmsh meshes around the "
                                "joints), got {}",
                                file.filename().string()));
      embed_joint_sets(scene);
    }
    if (ext == ".geo") {
      check_mesh_size(scene);
      const MeshingErrorsReported guard(
          fmt::format("{}: mesh.file: gmsh cannot mesh {}", scene.file.string(), file.string()));
      const MeshingProgress progress(file.filename().string(), quiet);
      gmsh::model::mesh::generate(2);
    }
    Mesh mesh = read_current_model(scene);
    if (static_cast<double>(mesh.triangles.size()) > static_cast<double>(max_triangles(scene)))
      input_error(scene.file, "mesh.max_triangles",
                  fmt::format("{} has {} triangles, more than {}: use a coarser mesh (mesh.size, "
                              "the .geo's size fields), or raise mesh.max_triangles",
                              file.filename().string(), mesh.triangles.size(), limit_text(scene)));
    return mesh;
  } catch (const std::string& e) { // gmsh 4.8 throws std::string
    input_error(scene.file, "mesh.file", fmt::format("gmsh cannot read {}: {}", file.string(), e));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    input_error(scene.file, "mesh.file",
                fmt::format("gmsh cannot read {}: {}", file.string(), e.what()));
  }
}

} // namespace fdemcl
