// Runs the real kernels on PoCL (or whatever `cpu` selects) for small hand-made models, so
// kernel tests compare device results with independent host computations.
#pragma once

#include "device.hpp"
#include "kernels/fdem_shared.h"
#include "model.hpp"
#include "solver.hpp"

#include <array>
#include <memory>
#include <vector>

namespace fdemcl::testing {

// A model of the given nodes and counter-clockwise triangles, one elastic material.
inline Model small_model(const std::vector<std::array<double, 2>>& nodes,
                         const std::vector<std::array<int, 3>>& triangles, double young = 20e9,
                         double poisson = 0.25, double density = 2650) {
  Mesh mesh;
  mesh.nodes = nodes;
  mesh.triangles = triangles;
  mesh.triangle_region.assign(triangles.size(), 0);
  mesh.regions = {"rock"};
  Scene scene;
  scene.file = "test.toml";
  Material m;
  m.region = "rock";
  m.density = density;
  m.young = young;
  m.poisson = poisson;
  scene.materials = {m};
  return build_model(scene, split_mesh(scene, mesh));
}

template <class Real> struct KernelRunner {
  using Real2 = std::array<Real, 2>;
  std::unique_ptr<Device> device;
  cl_program program = nullptr;
  const Model& model;
  Buffer nodes, f0inv, area, lame, eta, sigma0, damping_work, initial_stress_work, u, v, slots,
      status, stress;
  Buffer inv_mass, fix, offset, index, vhist, hist;

  explicit KernelRunner(const Model& m) : model(m) {
    device = std::make_unique<Device>(select_device("cpu", "test"));
    const bool dbl = std::is_same_v<Real, double>;
    program =
        device->build({"triangles.cl", "nodes.cl"},
                      build_options(FeaturePlan{}, dbl ? Precision::double_ : Precision::single,
                                    device->info().fp64));
    std::vector<int> tn;
    std::vector<Real> g, a, l, im;
    for (std::size_t t = 0; t < m.n_triangles(); ++t) {
      tn.insert(tn.end(), {m.triangles[t][0], m.triangles[t][1], m.triangles[t][2], 0});
      for (double x : m.f0inv[t])
        g.push_back(Real(x));
      a.push_back(Real(m.area[t]));
      l.insert(l.end(), {Real(m.materials[0].lambda), Real(m.materials[0].mu)});
    }
    for (double mass : m.mass)
      im.push_back(Real(1 / mass));
    nodes = device->buffer(tn);
    f0inv = device->buffer(g);
    area = device->buffer(a);
    lame = device->buffer(l);
    eta = device->buffer(0);
    sigma0 = device->buffer(0);
    damping_work = device->buffer(0);
    initial_stress_work = device->buffer(0);
    u = device->buffer(m.n_nodes() * sizeof(Real2));
    v = device->buffer(m.n_nodes() * sizeof(Real2));
    slots = device->buffer(static_cast<std::size_t>(m.n_slots) * sizeof(Real2));
    const StatusBlock clean{FDEM_NONE, FDEM_NONE, 0, 0, 0, 0, 0, {0}};
    status = device->buffer(sizeof clean, &clean);
    stress = device->buffer(m.n_triangles() * 4 * sizeof(Real));
    inv_mass = device->buffer(im);
    fix = device->buffer(m.fix.empty() ? std::vector<int>(m.n_nodes(), 0) : m.fix);
    offset = device->buffer(m.slot_offset);
    index = device->buffer(m.slot_index);
    vhist = device->buffer(0);
    hist = device->buffer(0);
  }

  void set_state(const std::vector<Real2>& uu, const std::vector<Real2>& vv) {
    device->write(u, uu.data(), uu.size() * sizeof(Real2));
    device->write(v, vv.data(), vv.size() * sizeof(Real2));
  }

  // Cauchy stress (sxx, syy, sxy, J) per triangle.
  std::vector<Real> triangle_stress() {
    Kernel k(program, "compute_triangle_stress");
    k.args(int(model.n_triangles()), nodes, f0inv, lame, eta, sigma0, u, v, stress);
    device->launch(k, model.n_triangles());
    std::vector<Real> s(4 * model.n_triangles());
    device->read(stress, s);
    return s;
  }

  // Corner forces, 3 per triangle (x, y each).
  std::vector<Real> triangle_forces(Real dt = 0) {
    Kernel k(program, "compute_triangle_forces");
    k.args(int(model.n_triangles()), nodes, f0inv, area, lame, eta, sigma0, u, v, dt, slots,
           damping_work, initial_stress_work, status);
    device->launch(k, model.n_triangles());
    std::vector<Real> f(6 * model.n_triangles());
    device->read(slots, f.data(), f.size() * sizeof(Real));
    return f;
  }

  // One leapfrog node update with the forces in the slots.
  void integrate(Real dt) {
    Kernel k(program, "integrate_nodes");
    k.args(int(model.n_nodes()), offset, index, slots, inv_mass, fix, Real2{0, 0}, dt, Real(0),
           vhist, hist, hist, hist, u, v, hist, hist, hist, hist);
    device->launch(k, model.n_nodes());
  }

  std::vector<Real> read(const Buffer& b, std::size_t n) {
    std::vector<Real> out(n);
    device->read(b, out);
    return out;
  }
};

} // namespace fdemcl::testing
