// Joint sets into the gmsh model (joint_set_mesh.hpp). The geometry work is joint_sets.cpp's;
// this file reads the regions from gmsh and writes the network back through its API (built-in
// kernel: the .geo files are).
#include "joint_set_mesh.hpp"

#include "joint_sets.hpp"

#include <fmt/format.h>
#include <gmsh.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace fdemcl {

std::string joint_set_curve(std::size_t index) {
  return fmt::format("joint_set.{}", index);
}

namespace {

using Point = std::array<double, 2>;

Point point_of(int tag) {
  std::vector<double> xyz;
  gmsh::model::getValue(0, tag, {}, xyz);
  return {xyz[0], xyz[1]};
}

// A boundary curve: its end points in its own direction and, for the clipping, straight
// pieces along it (one for a line, a polyline of `curved_pieces` otherwise).
struct Curve {
  int start = -1, end = -1; // point tags; -1 for a closed curve
  bool straight = false;
  std::vector<Segment> pieces;
  double sagitta = 0.0; // the largest distance of the curve from its pieces
};

constexpr int curved_pieces = 64;

Curve read_curve(int tag) {
  Curve c;
  std::string type;
  gmsh::model::getType(1, tag, type);
  c.straight = type == "Line";
  std::vector<double> lo, hi, xyz;
  gmsh::model::getParametrizationBounds(1, tag, lo, hi);
  const int n = c.straight ? 1 : curved_pieces;
  std::vector<double> u; // the pieces' ends, and between them the curve's midpoints
  for (int k = 0; k <= 2 * n; ++k)
    u.push_back(lo[0] + (hi[0] - lo[0]) * k / (2 * n));
  gmsh::model::getValue(1, tag, u, xyz);
  for (int k = 0; k < n; ++k) {
    const double* p = &xyz[6 * k];
    c.pieces.push_back({{p[0], p[1]}, {p[6], p[7]}});
    c.sagitta = std::max(c.sagitta, distance_to({p[3], p[4]}, c.pieces.back()));
  }
  gmsh::vectorpair ends;
  gmsh::model::getBoundary({{1, tag}}, ends, false, false, false);
  // tell start from end by position: the nearest point to each end of the parametrisation
  const auto nearest = [&](const Point& x) {
    int best = -1;
    double d = 1e300;
    for (const auto& [dim, p] : ends) {
      const Point q = point_of(p);
      if (std::hypot(q[0] - x[0], q[1] - x[1]) < d) {
        d = std::hypot(q[0] - x[0], q[1] - x[1]);
        best = p;
      }
    }
    return best;
  };
  c.start = nearest(c.pieces.front().a);
  c.end = nearest(c.pieces.back().b);
  return c;
}

struct Surface {
  std::vector<int> curves; // signed, as gmsh orients the boundary
  std::vector<Segment> boundary;
};

struct Group {
  int dim = 0, tag = 0;
  std::string name;
  std::vector<int> entities;
};

// A mesh size field's list of curves or surfaces (Distance's CurvesList, ...), which must follow
// the entities the joints split or rebuild, or the mesh loses its grading there.
struct FieldList {
  int field = 0;
  std::string option;
  int dim = 0;
  std::vector<double> tags;
};

// gmsh 4.8 has no getters for fields, but writes them into a .geo_unrolled: read them back.
std::vector<FieldList> read_field_lists() {
  const auto file = std::filesystem::temp_directory_path() /
                    fmt::format("fdemcl_fields_{}.geo_unrolled", ::getpid());
  gmsh::write(file.string());
  std::ifstream in(file);
  std::vector<FieldList> lists;
  std::string line;
  while (std::getline(in, line)) {
    int field = 0;
    char option[64] = {};
    int used = 0;
    if (std::sscanf(line.c_str(), "Field[%d].%63[A-Za-z] = {%n", &field, option, &used) != 2 ||
        used == 0)
      continue;
    const std::string name = option;
    const int dim = name == "CurvesList" || name == "EdgesList"     ? 1
                    : name == "SurfacesList" || name == "FacesList" ? 2
                                                                    : 0;
    if (dim == 0) continue;
    FieldList l{field, name, dim, {}};
    std::istringstream values(line.substr(used));
    for (double tag; values >> tag;) {
      l.tags.push_back(tag);
      values.ignore(1); // the comma
    }
    lists.push_back(l);
  }
  in.close();
  std::filesystem::remove(file);
  return lists;
}

// Points each field list at what its entities became.
void remap_field_lists(const std::vector<FieldList>& lists,
                       const std::function<std::vector<int>(int, int)>& became) {
  for (const auto& l : lists) {
    std::vector<double> tags;
    for (double t : l.tags)
      for (int r : became(l.dim, static_cast<int>(t)))
        tags.push_back(r);
    if (tags != l.tags) gmsh::model::mesh::field::setNumbers(l.field, l.option, tags);
  }
}

class Embedder {
public:
  explicit Embedder(const Scene& scene) : scene_(scene) {}

  void run() {
    read_groups();
    std::vector<JointSource> sources;
    std::vector<Segment> all_boundary;
    double scale = 0.0;
    for (std::size_t k = 0; k < scene_.joint_sets.size(); ++k)
      for (int s : region_surfaces(k))
        for (const auto& e : surface(s).boundary) {
          all_boundary.push_back(e);
          scale = std::max({scale, std::abs(e.a[0]), std::abs(e.a[1])});
        }
    const auto box = bounding_box(all_boundary);
    eps_ = 1e-9 * std::max(scale, std::hypot(box[2] - box[0], box[3] - box[1]));
    for (std::size_t k = 0; k < scene_.joint_sets.size(); ++k)
      sources.push_back(clipped_set(k));
    const JointNetwork net = build_network(sources, all_boundary, eps_);
    gmsh::vectorpair occ;
    gmsh::model::occ::getEntities(occ, 2);
    if (occ.empty())
      write(net);
    else
      write_occ(net);
  }

private:
  std::string key(std::size_t k, const char* what) const {
    return fmt::format("joint_set.{}.{}", k, what);
  }

  void read_groups() {
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    for (const auto& [dim, tag] : groups) {
      Group g{dim, tag, "", {}};
      gmsh::model::getPhysicalName(dim, tag, g.name);
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, g.entities);
      groups_.push_back(g);
    }
  }

  const std::vector<int>& region_surfaces(std::size_t k) {
    const std::string& region = scene_.joint_sets[k].region;
    for (const auto& g : groups_)
      if (g.dim == 2 && g.name == region) {
        for (int s : g.entities) {
          std::string type;
          gmsh::model::getType(2, s, type);
          if (type != "Plane")
            input_error(scene_.file, key(k, "region"),
                        fmt::format("surface {} of \"{}\" is a {} surface; joint sets need plane "
                                    "surfaces",
                                    s, region, type));
        }
        return g.entities;
      }
    std::string names;
    for (const auto& g : groups_)
      if (g.dim == 2) names += (names.empty() ? "\"" : ", \"") + g.name + "\"";
    input_error(scene_.file, key(k, "region"),
                fmt::format("no physical surface \"{}\" in {} (surfaces: {})", region,
                            scene_.mesh.file.filename().string(), names));
  }

  const Curve& curve(int tag) {
    auto it = curves_.find(tag);
    if (it == curves_.end()) it = curves_.emplace(tag, read_curve(tag)).first;
    return it->second;
  }

  const Surface& surface(int tag) {
    auto it = surfaces_.find(tag);
    if (it != surfaces_.end()) return it->second;
    Surface s;
    gmsh::vectorpair bounds;
    gmsh::model::getBoundary({{2, tag}}, bounds, false, true, false);
    for (const auto& [dim, c] : bounds) {
      s.curves.push_back(c);
      const auto& pieces = curve(std::abs(c)).pieces;
      s.boundary.insert(s.boundary.end(), pieces.begin(), pieces.end());
    }
    return surfaces_.emplace(tag, std::move(s)).first->second;
  }

  JointSource clipped_set(std::size_t k) {
    const JointSet& set = scene_.joint_sets[k];
    const auto& surfaces = region_surfaces(k);
    std::vector<Segment> boundary;
    for (int s : surfaces)
      boundary.insert(boundary.end(), surface(s).boundary.begin(), surface(s).boundary.end());
    std::vector<Segment> traces = set.segments;
    if (set.generated) try {
        traces = lay_out_joint_set(set, bounding_box(boundary));
      } catch (const std::invalid_argument& e) {
        input_error(scene_.file, key(k, "spacing"), e.what());
      }
    JointSource source{{}, set.min_length, set.merge_tolerance, set.min_crossing_angle};
    // each surface on its own: a joint across two surfaces ends on the curve between them
    for (int s : surfaces)
      for (const auto& t : traces)
        for (const auto& part : clip_to_region(t, surface(s).boundary, eps_))
          if (std::hypot(part.b[0] - part.a[0], part.b[1] - part.a[1]) >= set.min_length)
            source.traces.push_back(part);
    if (source.traces.empty())
      input_error(scene_.file, key(k, "region"),
                  fmt::format("no joint of the set lies in \"{}\" (longer than min_length = {})",
                              set.region, set.min_length));
    return source;
  }

  // The point of vertex p: an existing point there, or a new one, split into the straight
  // boundary curve it lies on.
  int point_for(const Point& p, std::size_t set) {
    for (const auto& [tag, c] : curves_)
      for (int q : {c.start, c.end})
        if (q >= 0 && std::hypot(point_of(q)[0] - p[0], point_of(q)[1] - p[1]) <= eps_) return q;
    const int tag = gmsh::model::geo::addPoint(p[0], p[1], 0.0, scene_.mesh.size.value_or(0.0));
    new_points_[tag] = p;
    for (const auto& [c, info] : curves_)
      for (const auto& piece : info.pieces)
        if (distance_to(p, piece) <= eps_) {
          if (!info.straight)
            input_error(scene_.file, key(set, "region"),
                        fmt::format("a joint ends on curve {} of \"{}\" at ({:.6g}, {:.6g}), "
                                    "which is not a straight line; joint sets are clipped only "
                                    "to straight boundaries",
                                    c, scene_.joint_sets[set].region, p[0], p[1]));
          splits_[c].push_back(tag);
          return tag;
        }
    return tag;
  }

  void write(const JointNetwork& net) {
    const auto fields = read_field_lists();
    // points, and which set first uses each vertex (for messages)
    std::vector<int> set_of(net.vertices.size(), -1);
    for (std::size_t i = 0; i < net.pieces.size(); ++i)
      for (int v : net.pieces[i])
        if (set_of[v] < 0) set_of[v] = net.piece_source[i];
    std::vector<int> point(net.vertices.size());
    for (std::size_t v = 0; v < net.vertices.size(); ++v)
      point[v] = point_for(net.vertices[v], set_of[v]);

    // lines, in the surface holding their midpoint
    std::map<int, std::vector<int>> lines_in; // old surface -> lines
    std::vector<std::vector<int>> set_lines(scene_.joint_sets.size());
    for (std::size_t i = 0; i < net.pieces.size(); ++i) {
      const auto [a, b] = net.pieces[i];
      const int k = net.piece_source[i];
      const int line = gmsh::model::geo::addLine(point[a], point[b]);
      set_lines[k].push_back(line);
      const Point mid{(net.vertices[a][0] + net.vertices[b][0]) / 2,
                      (net.vertices[a][1] + net.vertices[b][1]) / 2};
      for (int s : region_surfaces(k))
        if (inside_region(mid, surface(s).boundary)) {
          lines_in[s].push_back(line);
          break;
        }
    }

    // split boundary lines: curve -> its pieces in its own direction
    std::map<int, std::vector<int>> replaced;
    for (auto& [c, points] : splits_) {
      const Curve& info = curves_.at(c);
      const Point a = point_of(info.start);
      const auto from_start = [&](int p) { // new points only: gmsh has not synchronised them
        const Point& x = new_points_.at(p);
        return std::hypot(x[0] - a[0], x[1] - a[1]);
      };
      std::sort(points.begin(), points.end(),
                [&](int p, int q) { return from_start(p) < from_start(q); });
      points.erase(std::unique(points.begin(), points.end()), points.end());
      int from = info.start;
      for (int p : points) {
        replaced[c].push_back(gmsh::model::geo::addLine(from, p));
        from = p;
      }
      replaced[c].push_back(gmsh::model::geo::addLine(from, info.end));
    }

    // rebuild every surface bounded by a split line (the region's and its neighbours')
    std::map<int, int> new_surface;
    std::map<int, gmsh::vectorpair> embedded;
    gmsh::vectorpair all;
    gmsh::model::getEntities(all, 2);
    for (const auto& [dim, s] : all) {
      gmsh::vectorpair bounds;
      gmsh::model::getBoundary({{2, s}}, bounds, false, true, false);
      if (std::none_of(bounds.begin(), bounds.end(),
                       [&](const auto& b) { return replaced.count(std::abs(b.second)) > 0; }))
        continue;
      gmsh::model::mesh::getEmbedded(2, s, embedded[s]);
      new_surface[s] = rebuild(s, replaced);
    }
    gmsh::model::geo::synchronize();
    std::vector<std::pair<int, int>> gone;
    for (const auto& [c, pieces] : replaced)
      gone.push_back({1, c});
    gmsh::model::removeEntities(gone); // free curves now: no surface uses them

    // physical groups with their tags and names, on the new entities
    const auto renamed = [&](int dim, int e) {
      if (dim == 1 && replaced.count(e)) return replaced.at(e);
      if (dim == 2 && new_surface.count(e)) return std::vector<int>{new_surface.at(e)};
      return std::vector<int>{e};
    };
    restore_groups(fields, renamed, set_lines);
    for (const auto& [s, lines] : lines_in) {
      const int target = new_surface.count(s) ? new_surface.at(s) : s;
      gmsh::model::mesh::embed(1, lines, 2, target);
    }
    for (const auto& [s, entities] : embedded)
      for (const auto& [dim, tag] : entities)
        gmsh::model::mesh::embed(dim, {tag}, 2, new_surface.at(s));
  }

  // With OpenCASCADE, its `fragment` does what write() does by hand: it splits the surfaces
  // and their curves where the joints end and embeds the joints (gmsh's documentation of
  // mesh::embed), exactly also on curved curves. A joint that ends on a curved boundary ends on
  // the clipping's chord of it, inside the hole or short of the curve by at most the chord's
  // sagitta: it is lengthened past the curve by twice the sagitta, and fragment's piece beyond
  // the curve, outside every surface, is removed.
  void write_occ(const JointNetwork& net) {
    const double lc = scene_.mesh.size.value_or(0.0);
    std::vector<double> reach(net.vertices.size(), 0.0); // lengthening at a curved boundary
    for (std::size_t v = 0; v < net.vertices.size(); ++v)
      for (const auto& [c, info] : curves_)
        if (!info.straight)
          for (const auto& piece : info.pieces)
            if (distance_to(net.vertices[v], piece) <= eps_)
              reach[v] = std::max(reach[v], 2.0 * info.sagitta);
    std::vector<int> point(net.vertices.size(), -1);
    gmsh::vectorpair tools;
    std::vector<int> tool_set;
    for (std::size_t i = 0; i < net.pieces.size(); ++i) {
      std::array<int, 2> ends{};
      for (int k = 0; k < 2; ++k) {
        const int v = net.pieces[i][k], w = net.pieces[i][1 - k];
        const Point& p = net.vertices[v];
        if (reach[v] == 0.0) {
          if (point[v] < 0) point[v] = gmsh::model::occ::addPoint(p[0], p[1], 0.0, lc);
          ends[k] = point[v];
          continue;
        }
        const Point& q = net.vertices[w];
        const double l = std::hypot(p[0] - q[0], p[1] - q[1]);
        ends[k] = gmsh::model::occ::addPoint(p[0] + reach[v] * (p[0] - q[0]) / l,
                                             p[1] + reach[v] * (p[1] - q[1]) / l, 0.0, lc);
      }
      tools.push_back({1, gmsh::model::occ::addLine(ends[0], ends[1])});
      tool_set.push_back(net.piece_source[i]);
    }
    const auto fields = read_field_lists();
    gmsh::vectorpair objects, curves, out;
    gmsh::model::getEntities(objects, 2);
    gmsh::model::getEntities(curves, 1);
    for (const auto& [dim, c] : curves)
      curve(c); // read now: the fragment replaces them
    objects.insert(objects.end(), curves.begin(), curves.end());
    std::vector<gmsh::vectorpair> map;
    gmsh::model::occ::fragment(objects, tools, out, map);
    std::map<std::pair<int, int>, std::vector<int>> became; // old entity -> its pieces
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (objects[i].first == 2)
        for (const auto& [dim, tag] : map[i])
          became[objects[i]].push_back(tag);
    std::vector<std::vector<int>> set_lines(scene_.joint_sets.size());
    std::set<int> seen;
    for (std::size_t i = 0; i < tools.size(); ++i)
      for (const auto& [dim, tag] : map[objects.size() + i]) {
        if (!seen.insert(tag).second) continue;
        double x = 0, y = 0, z = 0;
        gmsh::model::occ::getCenterOfMass(1, tag, x, y, z);
        const auto& surfaces = region_surfaces(tool_set[i]);
        if (std::none_of(surfaces.begin(), surfaces.end(), [&](int s) {
              return inside_region({x, y}, surface(s).boundary);
            }))
          gmsh::model::occ::remove({{1, tag}});
        else
          set_lines[tool_set[i]].push_back(tag);
      }
    gmsh::model::occ::synchronize();
    // The old curves' pieces are found by position, not from the fragment's map: gmsh 4.8's map
    // names a curve that no joint reaches (a borehole wall) by its old tag, though OpenCASCADE
    // gave it a new one, and its physical curve and size fields would name a curve that is gone.
    gmsh::vectorpair now;
    gmsh::model::getEntities(now, 1);
    for (const auto& [dim, n] : now) {
      if (seen.count(n)) continue; // a joint
      std::vector<double> lo, hi, xyz;
      gmsh::model::getParametrizationBounds(1, n, lo, hi);
      gmsh::model::getValue(1, n, {0.5 * (lo[0] + hi[0])}, xyz);
      for (const auto& [dim_c, c] : curves) {
        const Curve& old = curve(c);
        if (std::any_of(old.pieces.begin(), old.pieces.end(), [&](const Segment& piece) {
              return distance_to({xyz[0], xyz[1]}, piece) <= old.sagitta + eps_;
            }))
          became[{1, c}].push_back(n);
      }
    }
    const auto renamed = [&](int dim, int e) {
      const auto it = became.find({dim, e});
      return it == became.end() ? std::vector<int>{e} : it->second;
    };
    restore_groups(fields, renamed, set_lines);
  }

  // The .geo's physical groups, with their tags and names, and its size fields' curve lists, on
  // the entities each old one became (renamed(dim, tag)), then one group per set.
  template <class Renamed>
  void restore_groups(const std::vector<FieldList>& fields, const Renamed& renamed,
                      const std::vector<std::vector<int>>& set_lines) {
    remap_field_lists(fields, renamed);
    gmsh::model::removePhysicalGroups();
    for (const auto& g : groups_) {
      std::vector<int> entities;
      for (int e : g.entities)
        for (int r : renamed(g.dim, e))
          entities.push_back(r);
      std::sort(entities.begin(), entities.end()); // a fragment may map two entities to one
      entities.erase(std::unique(entities.begin(), entities.end()), entities.end());
      gmsh::model::addPhysicalGroup(g.dim, entities, g.tag);
      if (!g.name.empty()) gmsh::model::setPhysicalName(g.dim, g.tag, g.name);
    }
    add_set_groups(set_lines);
  }

  // One physical curve per set, named joint_set_curve(k).
  void add_set_groups(const std::vector<std::vector<int>>& set_lines) {
    for (std::size_t k = 0; k < set_lines.size(); ++k) {
      const std::string name = joint_set_curve(k);
      for (const auto& g : groups_)
        if (g.dim == 1 && g.name == name)
          input_error(scene_.file, key(k, "region"),
                      fmt::format("{} already has a physical curve \"{}\", the name the set's "
                                  "joints take",
                                  scene_.mesh.file.filename().string(), name));
      gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, set_lines[k]), name);
    }
  }

  // A plane surface like `s` on the split lines: its boundary chained into loops, the loop of
  // largest area first (gmsh's exterior), the holes after.
  int rebuild(int s, const std::map<int, std::vector<int>>& replaced) {
    gmsh::vectorpair bounds;
    gmsh::model::getBoundary({{2, s}}, bounds, false, true, false);
    std::vector<int> left;
    for (const auto& b : bounds)
      left.push_back(b.second);
    const auto from = [&](int c) { return c > 0 ? curve(c).start : curve(-c).end; };
    const auto to = [&](int c) { return c > 0 ? curve(c).end : curve(-c).start; };
    std::vector<std::pair<double, std::vector<int>>> loops; // |area|, curves
    while (!left.empty()) {
      std::vector<int> loop{left.front()};
      left.erase(left.begin());
      while (to(loop.back()) != from(loop.front())) {
        const auto next = std::find_if(left.begin(), left.end(),
                                       [&](int c) { return from(c) == to(loop.back()); });
        if (next == left.end())
          throw std::runtime_error(fmt::format("the boundary of surface {} is not closed", s));
        loop.push_back(*next);
        left.erase(next);
      }
      double area = 0.0;
      std::vector<int> curves;
      for (int c : loop) {
        for (const auto& p : curve(std::abs(c)).pieces)
          area += (c > 0 ? 1 : -1) * (p.a[0] * p.b[1] - p.b[0] * p.a[1]) / 2;
        const auto r = replaced.find(std::abs(c));
        if (r == replaced.end()) {
          curves.push_back(c);
        } else if (c > 0) {
          curves.insert(curves.end(), r->second.begin(), r->second.end());
        } else {
          for (auto it = r->second.rbegin(); it != r->second.rend(); ++it)
            curves.push_back(-*it);
        }
      }
      loops.push_back({std::abs(area), curves});
    }
    std::stable_sort(loops.begin(), loops.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<int> loop_tags;
    for (const auto& [area, curves] : loops)
      loop_tags.push_back(gmsh::model::geo::addCurveLoop(curves));
    const int tag = gmsh::model::geo::addPlaneSurface(loop_tags);
    gmsh::model::geo::remove({{2, s}});
    return tag;
  }

  const Scene& scene_;
  double eps_ = 0.0;
  std::vector<Group> groups_;
  std::map<int, Curve> curves_;
  std::map<int, Surface> surfaces_;
  std::map<int, std::vector<int>> splits_; // boundary curve -> new points on it
  std::map<int, Point> new_points_;        // point tag -> position
};

} // namespace

void embed_joint_sets(const Scene& scene) {
  Embedder(scene).run();
}

} // namespace fdemcl
