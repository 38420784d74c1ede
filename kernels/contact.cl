/* Contact between triangles (SPEC 4): Munjiza's potential force on each contactor edge clipped
 * to the target (kernels/contact_physics.h), every pair both ways, Coulomb friction with a
 * tangential spring per contactor edge. Each pair writes its six node forces into its own slots
 * (no atomics); integrate_nodes gathers them through the contact node -> slot list. */
#include "overlap_physics.h"

FDEM_FN Vec2 vec2(REAL2 a) {
  Vec2 r;
  r.x = a.x;
  r.y = a.y;
  return r;
}

/* Area coordinates of p in triangle (a, b, c). */
FDEM_FN void area_coordinates(Vec2 p, Vec2 a, Vec2 b, Vec2 c, REAL l[3]) {
  const REAL det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  const REAL l1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / det;
  const REAL l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
  l[0] = 1 - l1 - l2;
  l[1] = l1;
  l[2] = l2;
}

/* Stores a pair's state only where it changes: most candidate pairs hold zero springs step
 * after step, and a cache line not written is not written back. (The springs and potentials
 * this kernel computes are never -0, so != tells every change.) */
FDEM_FN void store_state(__global REAL* state, REAL value) {
  if (*state != value) *state = value;
}

/* The machine epsilon of REAL squared: an overlap potential (an area) at most this fraction of
 * the target's area is an overlap no deeper than the rounding of the triangle's size. */
#define CONTACT_NEGLIGIBLE_OVERLAP (sizeof(REAL) == 4 ? 1.42e-14f : 4.93e-32f)

/* The velocities of a pair's six nodes, gathered only by the pairs that need them: those that
 * push (friction) or pushed last step (the work); most candidate pairs do neither. */
FDEM_FN void gather_velocities(__global const REAL2* v, const int node[6], REAL2 vel[6]) {
  for (int k = 0; k < 6; ++k)
    vel[k] = v[node[k]];
}

__kernel void compute_contact_forces(const int n_pairs, __global const int8* pair_nodes,
                                     __global const REAL2* pair_ref,
                                     __global const fdem_int* joint_flags, __global const REAL2* u,
                                     __global const REAL2* v, const REAL pc, const REAL pt,
                                     const REAL mu, const REAL dt, __global REAL* friction,
                                     __global REAL2* contact_force, __global int* contact_loaded,
                                     __global ACC* contact_work) {
  const int p = get_global_id(0);
  const bool active = p < n_pairs;
  /* Stage 1, the gathers: the pair's six nodes and their positions relative to the pair's first
   * node, whose reference part the pair carries (CONTACT_PAIR_REFS). The barrier after it ends
   * the stage for the whole work group: a CPU runtime runs each stage as one loop over the
   * group's items, so the gathers of its pairs overlap their cache misses instead of each
   * pair's waiting behind the last one's clipping (README "Performance": the largest single
   * gain, a quarter of the fractured bench's contact kernel); on a GPU it costs one barrier.
   * No item returns before it. */
  int node[6] = {0, 0, 0, 0, 0, 0};
  Vec2 x[6];
  bool acting_joint = true; /* a joint that still acts keeps the pair out of contact (SPEC 4) */
  if (active) {
    const int8 entry = pair_nodes[p];
    node[0] = entry.s0;
    node[1] = entry.s1;
    node[2] = entry.s2;
    node[3] = entry.s3;
    node[4] = entry.s4;
    node[5] = entry.s5;
    const int joint = entry.s6; /* CONTACT_PAIR_JOINT */
    acting_joint = joint >= 0 && !(joint_flags[joint] & JOINT_HANDED);
    __global const REAL2* ref = pair_ref + CONTACT_PAIR_REFS * p;
    const REAL2 u0 = u[node[0]];
    x[0] = vec2((REAL2)(0, 0));
    for (int k = 1; k < 6; ++k)
      x[k] = vec2(ref[k - 1] + (u[node[k]] - u0));
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  if (!active) return;

  /* Stage 2, the forces */
  __global REAL2* slot = contact_force + CONTACT_SLOTS * p;
  __global REAL* spring = friction + CONTACT_STATE * p;
  __global REAL* ignored = spring + CONTACT_SPRINGS; /* potential each way started with */
  REAL2 f[6] = {(REAL2)(0, 0), (REAL2)(0, 0), (REAL2)(0, 0),
                (REAL2)(0, 0), (REAL2)(0, 0), (REAL2)(0, 0)};
  REAL2 vel[6];
  bool have_vel = false;
  if (!acting_joint) {
    /* Triangles whose bounding boxes are apart exert no force on each other: such candidate
     * pairs (near, within the broad phase's buffer) skip the clipping, and their springs reset
     * as the clipping would reset them (throw_blast's histories are bitwise the same). */
    const bool apart = fmax(fmax(x[0].x, x[1].x), x[2].x) < fmin(fmin(x[3].x, x[4].x), x[5].x) ||
                       fmax(fmax(x[3].x, x[4].x), x[5].x) < fmin(fmin(x[0].x, x[1].x), x[2].x) ||
                       fmax(fmax(x[0].y, x[1].y), x[2].y) < fmin(fmin(x[3].y, x[4].y), x[5].y) ||
                       fmax(fmax(x[3].y, x[4].y), x[5].y) < fmin(fmin(x[0].y, x[1].y), x[2].y);
    for (int dir = 0; dir < 2 && !apart; ++dir) {
      const int c = 3 * dir, t = 3 - c; /* contactor and target offsets */
      /* A pair that meets already overlapping (it became a candidate, or was handed over, with
       * its faces inside each other) pushes back only against what it overlaps beyond that. The
       * overlap is measured by this direction's potential energy over pc, e; the force is scaled
       * by 1 - e0 / e, a function of e alone, so it stays the gradient of a potential and does no
       * net work over a cycle; e0 = min(e0, e) follows the overlap down as it shrinks, with no
       * force there, so the contact never fires such faces apart (docs/physics.md 4). e0 is 0
       * for a pair that met from outside, and then e is not needed. An e0 of rounding size,
       * CONTACT_NEGLIGIBLE_OVERLAP of the target's area or less (an overlap no deeper than
       * the rounding of its size: faces that meet exactly, as blocks side by side or a closed
       * joint's), is none, so that such pairs do not compute e at every step. */
      REAL keep = 1;
      REAL e0 = ignored[dir];
      if (e0 != 0) {
        const Vec2 tc[3] = {x[c], x[c + 1], x[c + 2]}, tt[3] = {x[t], x[t + 1], x[t + 2]};
        const REAL energy = triangle_contact_potential(tc, tt);
        e0 = e0 == CONTACT_UNSET ? energy : fmin(e0, energy);
        if (e0 <= (REAL)CONTACT_NEGLIGIBLE_OVERLAP * (REAL)0.5 *
                      contact_target_area2(x[t], x[t + 1], x[t + 2]))
          e0 = 0;
        store_state(&ignored[dir], e0);
        keep = energy > e0 ? 1 - e0 / energy : 0;
      }
      /* The area coordinates of the contactor's corners in the target, each shared by two
       * edges. A contactor wholly outside one of the target's sides, or on its line, touches
       * it with no edge (each edge has l_i <= 0 at both ends: edge_contact_at); three in four
       * directions of the pairs whose boxes overlap are so (README "Performance"). So the target's
       * sides are taken one at a time, on the doubled areas that target_coordinates scales by
       * 1 / area2 > 0 (doubled_coordinate), which have the same signs; the first side with the
       * contactor beyond it ends the test, before the other sides, the target's degeneracy test
       * and the division. A contactor that is not outside gets target_coordinates' values. */
      REAL l_corner[3][3];
      bool outside = !(doubled_area(x[t], x[t + 1], x[t + 2]) > 0);
      for (int i = 0; i < 3 && !outside; ++i) {
        for (int k = 0; k < 3; ++k)
          l_corner[k][i] = doubled_coordinate(x[c + k], x[t + (i + 1) % 3], x[t + (i + 2) % 3]);
        outside = l_corner[0][i] <= 0 && l_corner[1][i] <= 0 && l_corner[2][i] <= 0;
      }
      const REAL area2 = outside ? 0 : contact_target_area2(x[t], x[t + 1], x[t + 2]);
      outside = !(area2 > 0);
      if (!outside) {
        const REAL inv2a = 1 / area2;
        for (int k = 0; k < 3; ++k)
          for (int i = 0; i < 3; ++i)
            l_corner[k][i] *= inv2a;
      }
      for (int e = 0; e < 3; ++e) {
        const int i0 = c + e, i1 = c + (e + 1) % 3;
        REAL s = 0; /* an edge that pushes nothing lets its spring go */
        const EdgeContact ec =
            outside ? contact_none(x[i0], contact_vec2(0, 0))
                    : edge_contact_at(x[i0], x[i1], l_corner[e], l_corner[(e + 1) % 3], pc);
        const REAL pushed = keep * ec.magnitude;
        if (pushed > 0) {
          s = spring[3 * dir + e];
          if (!have_vel) gather_velocities(v, node, vel);
          have_vel = true;
          f[i0] += keep * (REAL2)(ec.f_edge[0].x, ec.f_edge[0].y);
          f[i1] += keep * (REAL2)(ec.f_edge[1].x, ec.f_edge[1].y);
          for (int k = 0; k < 3; ++k)
            f[t + k] += keep * (REAL2)(ec.f_target[k].x, ec.f_target[k].y);
          /* tangential spring at the point of application: slip of the contactor edge's point
           * against the target's material point there; capped by Coulomb (SPEC 4) */
          const REAL2 d = (REAL2)(x[i1].x - x[i0].x, x[i1].y - x[i0].y);
          const REAL len2 = dot(d, d);
          const REAL2 tg = d * ((REAL)1 / sqrt(len2));
          const REAL a = clamp(((ec.point.x - x[i0].x) * d.x + (ec.point.y - x[i0].y) * d.y) / len2,
                               (REAL)0, (REAL)1);
          REAL l[3];
          area_coordinates(ec.point, x[t], x[t + 1], x[t + 2], l);
          const REAL2 v_edge = (1 - a) * vel[i0] + a * vel[i1];
          const REAL2 v_target = l[0] * vel[t] + l[1] * vel[t + 1] + l[2] * vel[t + 2];
          s += dot(v_edge - v_target, tg) * dt;
          REAL ft = -pt * s;
          const REAL cap = mu * pushed;
          if (fabs(ft) > cap) {
            ft = copysign(cap, ft);
            s = -ft / pt;
          }
          const REAL2 fv = ft * tg;
          f[i0] += (1 - a) * fv;
          f[i1] += a * fv;
          for (int k = 0; k < 3; ++k)
            f[t + k] -= l[k] * fv;
        }
        store_state(&spring[3 * dir + e], s);
      }
    }
    if (apart) {
      for (int k = 0; k < CONTACT_STATE; ++k)
        store_state(&spring[k], 0); /* the ignored potentials too */
    }
  } else {
    for (int k = 0; k < CONTACT_SPRINGS; ++k)
      store_state(&spring[k], 0); /* the ignored potentials stay unset until the joint lets go */
  }
  /* work done on the contact, trapezoidal with last step's forces (as in nodes.cl). A pair
   * with no force now nor last step (contact_loaded: any of its slots nonzero) does none and
   * keeps its zero slots, without reading them. */
  bool loaded = false;
  for (int k = 0; k < 6; ++k)
    loaded = loaded || f[k].x != 0 || f[k].y != 0;
  const int was_loaded = contact_loaded[p];
  if (!loaded && !was_loaded) return;
  if (!have_vel) gather_velocities(v, node, vel);
  ACC w = 0;
  for (int k = 0; k < 6; ++k)
    w += (ACC)dot(vel[k], slot[k] + f[k]);
  contact_work[p] -= (ACC)0.5 * (ACC)dt * w;
  for (int k = 0; k < 6; ++k)
    slot[k] = f[k];
  if (was_loaded != loaded) contact_loaded[p] = loaded;
}
