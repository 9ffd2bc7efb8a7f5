// Contact laws between spheres and between a sphere and a wall, as small pure functions.
//
// Conventions (SI throughout). For a pair (i, j) the kernel fills ContactKinematics:
//   del    = x_i - x_j (for a wall: x_i minus the wall's closest point), so n = del / r points
//            from j to i;
//   overlap δ = R_i + R_j - r > 0 (for a wall: R_i - r);
//   r_eff  = R_i R_j / (R_i + R_j) (plane: R_i; inside of a cylinder of radius R_w:
//            R_i R_w / (R_w - R_i)), m_eff = m_i m_j / (m_i + m_j) (wall: m_i);
//   v_rel  = v_i - v_j (wall: v_i minus the wall's velocity at the contact point);
//   w_arm  = (a_i ω_i + a_j ω_j) / r, with a_i, a_j the lever arms of the law (see kArms).
// The tangential relative velocity at the contact point is then v_t = v_rel - (v_rel·n) n -
// w_arm × del. A law returns the force on i (j gets the opposite) and tor = n × f_t; the
// torques are τ_i -= a_i tor, τ_j -= a_j tor.
//
// `shear` is the tangential spring's elongation ξ (m), kept per contact across steps and
// neighbour-list rebuilds. With update = false the law leaves ξ alone (LAMMPS does so in its
// setup force call).
//
// Every law also reports the energy its dampers and its friction slider removed during the step
// (J), which the collision ledger records; these terms cost nothing when not used (inlined).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "dem/vec3.h"

// The laws' compute() is inlined into every force loop (a loop that calls it pays for passing
// the kinematics through memory): forced, because simulation.cc instantiates so many loops that
// GCC's per-unit inlining budget ran out for some (seventh session: the bed's wall loop with
// lammps_hertz_history called it and took 3.5x its time).
#if defined(__GNUC__)
#define CLINKER_LAW_INLINE __attribute__((always_inline)) inline
#else
#define CLINKER_LAW_INLINE inline
#endif

namespace clinker::dem {

struct ContactKinematics {
  Vec3 del;
  double r = 0, rinv = 0, rsqinv = 0;
  double overlap = 0;
  double r_eff = 0, m_eff = 0;
  Vec3 v_rel;
  Vec3 w_arm;
  Vec3 w_rel;  // ω_i - ω_j (wall: ω_i - the wall's angular velocity), for rolling resistance
};

struct ContactForce {
  Vec3 force;                    // on i
  Vec3 tor;                      // n × f_t
  double normal_force = 0;       // signed magnitude along n (> 0 pushes i away from j)
  double normal_dissipated = 0;  // J removed by the normal damper during dt
  double shear_dissipated = 0;   // J removed by the tangential damper and the friction slider
  double elastic_energy = 0;     // J stored in the normal spring (hertz_mindlin: and the
                                 // tangential spring, ½ k_t |ξ|²; the other laws exclude it)
  Vec3 rolling;                  // rolling-resistance torque on i (j gets the opposite)
};

// Rolling resistance, constant-torque form (Zhou et al., Physica A 269, 536, 1999; "model A" of
// Ai et al., Powder Technol. 206, 269, 2011): M_r = -μ_r R* |f_n| ω_rel/|ω_rel|. Its energy,
// -M_r·ω_rel dt, is counted as shear dissipation. Alone, this form chatters near ω_rel = 0: a
// couple that reverses the relative spin within a step flips sign every step, and books
// |M_r| |ω_rel| dt each time with no energy lost (a 2 mm clinker particle pressed by a ball in
// the P6 flips by ~400 rad/s a step). So |M_r| is at most a quarter of the couple that would stop
// the relative spin within the step, I* |ω_rel| / (4 dt), with I* = 0.4 m* R*²: for two spheres
// no more than their reduced moment of inertia, for a plane the particle's own I_i (inside a
// cylinder of radius R_w, I_i (R_w / (R_w - R_i))²). A quarter, because a particle's contacts
// add up: one limit per contact (a whole I*) still let a clinker particle nipped between balls
// and the wall chatter, and the P6's contacts booked 19 % more than its walls put in (3.2 % with
// the quarter, 4.3 % without rolling resistance: docs/mill-studies.md, "P6 with clinker: rolling
// resistance and a finer feed"). With the quarter up to eight
// contacts as heavy as a wall cannot reverse a particle's spin. Our regularisation; the
// spring-dashpot form (Ai et al.'s model C) is not built.
inline Vec3 rolling_torque(double mu_r, double r_eff, double m_eff, double fn, Vec3 w_rel,
                           double dt) {
  const double w2 = norm2(w_rel);
  if (mu_r == 0.0 || w2 == 0.0) return Vec3{};
  const double w = std::sqrt(w2);
  const double stop = 0.1 * m_eff * r_eff * r_eff * w / dt;  // (0.4 m* R*²) ω / (4 dt)
  return (-std::min(mu_r * r_eff * std::fabs(fn), stop) / w) * w_rel;
}

// Adhesion, in the form of Derjaguin, Muller & Toporov (J. Colloid Interface Sci. 53, 314,
// 1975; "DMT"): while two surfaces touch (δ > 0) they attract with the DMT pull-off force
// 2π W R*, W the work of adhesion (J/m², the energy per area that separating them takes: the
// paper's agglomeration energy of rejoined clinker faces). A constant force is conservative,
// so the laws book its work as elastic energy, -f_a δ, not as dissipation, and the Coulomb and
// rolling limits take the contact's own compressive force (elastic plus damper, without f_a):
// an adhesive contact at zero net load still has friction, as DMT's contact area has. Its
// pull-off is the DMT value, 4/3 of JKR's 1.5 π W R* (Johnson, Kendall & Roberts, Proc. R. Soc.
// A 324, 301, 1971), whose hysteresis a constant force does not have: a pair that touches
// separates at δ = 0 as without adhesion, so adhesion holds particles against steady pulls
// (a turning ball's centripetal pull), not against impacts. Our choice, for its one parameter.
inline double adhesion_force(double work_of_adhesion, double r_eff) {
  return 2.0 * M_PI * work_of_adhesion * r_eff;
}

// Lever arms of a law: the distance from each centre to the point where the force acts.
enum class Arms {
  kRadius,        // a_i = R_i (LAMMPS). Total angular momentum then changes by O(δ/R) |f_t| r.
  kContactPoint,  // a_i = r R_i / (R_i + R_j), so a_i + a_j = r: angular momentum is exact.
};

// Coulomb limit shared by the tangential springs: if |f_t| > μ|f_n|, scale f_t onto the cone and
// set ξ so that the spring-plus-damper force equals the scaled force (Cundall & Strack 1979;
// LAMMPS pair gran/hertz/history). With μ = 0 the spring is reset.
inline void coulomb_limit(Vec3& shear, Vec3& fs, Vec3 vtr, double spring, double damper,
                          double limit) {
  const double fs2 = norm2(fs);
  if (fs2 <= limit * limit) return;
  if (spring == 0.0 || limit == 0.0 || norm2(shear) == 0.0) {
    fs = Vec3{};
    shear = Vec3{};
    return;
  }
  const double ratio = limit / std::sqrt(fs2);
  shear.x = ratio * (shear.x + damper * vtr.x / spring) - damper * vtr.x / spring;
  shear.y = ratio * (shear.y + damper * vtr.y / spring) - damper * vtr.y / spring;
  shear.z = ratio * (shear.z + damper * vtr.z / spring) - damper * vtr.z / spring;
  fs = ratio * fs;
}

// Energy the tangential force removed from the relative motion during one step (J): -f_t·v_t dt.
// Over a whole contact this is exactly what the damper and the slider dissipated, because the
// spring's stored energy vanishes at separation (its stiffness does, for Hertz-Mindlin and
// LAMMPS's law; the linear law resets ξ). During a contact it includes the energy stored in
// the tangential spring, which the energy account does not count as elastic.
inline double tangential_dissipation(Vec3 fs, Vec3 vt, double dt) { return -dot(fs, vt) * dt; }

// Energy the tangential force dissipated during one step (J), to second order in dt, for laws
// that store the tangential spring's energy U = ½ k_t |ξ|² as elastic (Hertz–Mindlin):
//   D = W - (U_after - U_before),  W = -½ (f_t,before + f_t,after)·v_t dt,
// with f_t,before the force of the previous evaluation and v_t the half-step velocity of the
// drift between the two evaluations. Velocity Verlet changes the kinetic energy by exactly the
// trapezoid work ½ (F_n + F_(n+1))·(x_(n+1) - x_n), up to a term that telescopes; the one-sided
// -f_t,after·v_t dt of tangential_dissipation misses ½ (f_t,before - f_t,after)·v_t dt, which
// for a sticking spring is ½ k_t |v_t|² dt² every step, always of one sign: over a contact it
// adds up to a fraction ~ ω dt of the energy the spring turns over (9–18 % of the impact energy
// in the bonded impacts of lib/fracture with μ = 1, docs/fracture.md "Energy ledger").
// In steady sliding (f_t = μ f_n both times, U constant) D = μ f_n |v_t| dt exactly: the Coulomb
// slider's μ F_n × slip. The part of U that the spring loses when its stiffness falls with the
// overlap (Mindlin's k_t ∝ sqrt(δ)) is counted as dissipated, and the part it gains as negative
// dissipation, so that the total stays the work done.
inline double tangential_step_dissipation(Vec3 fs_before, Vec3 fs_after, Vec3 vt, double dt,
                                          double spring_before, double spring_after) {
  return -0.5 * dot(fs_before + fs_after, vt) * dt - (spring_after - spring_before);
}

// The tangential force of the previous evaluation, for tangential_step_dissipation, rebuilt from
// the spring's elongation before this step's increment and the previous stiffness, with the
// damper at this step's velocity (an O(dt) error on the damper term alone), held to the Coulomb
// cone `limit` of the previous normal force (the cone had clipped it if it lies outside: the
// reset at μ = 0 or f_n = 0 leaves ξ = 0 but no damper force).
inline Vec3 previous_tangential_force(Vec3 shear_before, Vec3 vt, double kt, double ct,
                                      double limit) {
  Vec3 fs = -kt * shear_before - ct * vt;
  const double f2 = norm2(fs);
  if (f2 > limit * limit) fs = (limit / std::sqrt(f2)) * fs;
  return fs;
}

// ---------------------------------------------------------------------------------------------
// lammps_hertz_history: exactly LAMMPS's pair_style gran/hertz/history (and fix wall/gran
// hertz/history), version 29 Sep 2021, dampflag 1 or 0, limit_damping optional.
//   f_n = sqrt(δ r_eff) (k_n δ - m_eff γ_n v_n) n,
//   f_t = -sqrt(δ r_eff) (k_t ξ + m_eff γ_t v_t), |f_t| ≤ μ |f_n|.
// k_n, k_t in Pa (force/area), γ_n, γ_t in 1/(m s). Reference: LAMMPS documentation of
// pair_style gran/hertz/history; Brilliantov et al. 1996; Silbert et al. 2001; Zhang & Makse 2005.
struct LammpsHertzHistory {
  static constexpr std::string_view kName = "lammps_hertz_history";
  static constexpr Arms kArms = Arms::kRadius;
  static constexpr bool kRolling = false;
  struct Params {
    double kn = 0, kt = 0, gamma_n = 0, gamma_t = 0, friction = 0;
    bool limit_damping = false;
  };

  template <bool kEnergy = true>
  CLINKER_LAW_INLINE static ContactForce compute(const Params& p, const ContactKinematics& k,
                                                 Vec3& shear, bool update, double dt) {
    const Vec3 del = k.del;
    const Vec3 vr = k.v_rel;
    const double vnnr = dot(vr, del);
    const Vec3 vn = (vnnr * k.rsqinv) * del;
    const Vec3 vt = vr - vn;
    const double damp = k.m_eff * p.gamma_n * vnnr * k.rsqinv;
    double ccel = p.kn * k.overlap * k.rinv - damp;
    const double polyhertz = std::sqrt(k.overlap * k.r_eff);
    ccel *= polyhertz;
    if (p.limit_damping && ccel < 0.0) ccel = 0.0;

    const Vec3 wr = k.w_arm;
    const Vec3 vtr{vt.x - (del.z * wr.y - del.y * wr.z), vt.y - (del.x * wr.z - del.z * wr.x),
                   vt.z - (del.y * wr.x - del.x * wr.y)};
    if (update) shear += dt * vtr;
    const double rsht = dot(shear, del) * k.rsqinv;
    if (update) shear -= rsht * del;

    const double damper = k.m_eff * p.gamma_t;
    Vec3 fs{-polyhertz * (p.kt * shear.x + damper * vtr.x),
            -polyhertz * (p.kt * shear.y + damper * vtr.y),
            -polyhertz * (p.kt * shear.z + damper * vtr.z)};
    const double fn_limit = p.friction * std::fabs(ccel * k.r);
    ContactForce out;
    const double fs2 = norm2(fs);
    if (fs2 > fn_limit * fn_limit) {
      if (norm2(shear) != 0.0 && p.kt != 0.0) {
        const double ratio = fn_limit / std::sqrt(fs2);
        shear.x = ratio * (shear.x + damper * vtr.x / p.kt) - damper * vtr.x / p.kt;
        shear.y = ratio * (shear.y + damper * vtr.y / p.kt) - damper * vtr.y / p.kt;
        shear.z = ratio * (shear.z + damper * vtr.z / p.kt) - damper * vtr.z / p.kt;
        fs = ratio * fs;
      } else {
        fs = Vec3{};
      }
    }
    out.force = Vec3{del.x * ccel + fs.x, del.y * ccel + fs.y, del.z * ccel + fs.z};
    out.tor = k.rinv * cross(del, fs);
    out.normal_force = ccel * k.r;
    if constexpr (kEnergy) {
      // What the damper removed, from the force really applied (clipping included):
      // -(f_n - f_elastic) v_n dt.
      const double vn_scalar = vnnr * k.rinv;
      out.normal_dissipated = -(ccel * k.r - polyhertz * p.kn * k.overlap) * vn_scalar * dt;
      out.shear_dissipated = tangential_dissipation(fs, vtr, dt);
      out.elastic_energy = 0.4 * p.kn * polyhertz * k.overlap * k.overlap;
    }
    return out;
  }
};

// ---------------------------------------------------------------------------------------------
// hertz + mindlin: Hertz normal force with a viscous damper, Mindlin's tangential stiffness
// with the incremental (Cundall & Strack) spring, a tangential damper and Coulomb friction.
//   f_n = (4/3) E* sqrt(r_eff) δ^{3/2} - c_n v_n,     k_t = 8 G* sqrt(r_eff δ),
//   f_t = -k_t ξ - c_t v_t,  |f_t| ≤ μ f_n.
// Dampers: either constant coefficients c_n = γ_n, c_t = γ_t (N s/m, as the paper's
// γ_n = 1e-7 N s/m), or from a restitution coefficient e (Tsuji et al. 1992 form, as in
// EDEM/LIGGGHTS): c = 2 sqrt(5/6) β sqrt(S m_eff), β = -ln e / sqrt(ln² e + π²),
// S_n = 2 E* sqrt(r_eff δ), S_t = 8 G* sqrt(r_eff δ). The restitution this gives is not exactly
// e for Hertz (the test integrates the law's own ODE). The normal force is clipped at zero
// unless allow_tensile; adhesion (work_of_adhesion > 0, adhesion_force) then pulls on top.
// References: Hertz 1882; Mindlin 1949; Mindlin & Deresiewicz 1953; Cundall & Strack 1979;
// Johnson, Contact Mechanics (1985), ch. 4 and 7; Tsuji, Tanaka & Ishida 1992.
struct HertzMindlin {
  static constexpr std::string_view kName = "hertz_mindlin";
  static constexpr Arms kArms = Arms::kContactPoint;
  static constexpr bool kRolling = true;
  struct Params {
    double e_star = 0;  // 1/E* = (1-ν1²)/E1 + (1-ν2²)/E2, Pa
    double g_star = 0;  // 1/G* = (2-ν1)/G1 + (2-ν2)/G2, Pa
    double friction = 0;
    double gamma_n = 0, gamma_t = 0;  // N s/m, used when beta == 0
    double beta = 0;  // -ln e / sqrt(ln² e + π²); > 0 selects restitution damping
    bool allow_tensile = false;
    double rolling_friction = 0;  // μ_r (dimensionless), see rolling_torque
    double work_of_adhesion = 0;  // W (J/m²), see adhesion_force
  };

  template <bool kEnergy = true>
  CLINKER_LAW_INLINE static ContactForce compute(const Params& p, const ContactKinematics& k,
                                                 Vec3& shear, bool update, double dt) {
    const Vec3 n = k.rinv * k.del;
    const double vn = dot(k.v_rel, n);
    const double sqrt_rd = std::sqrt(k.r_eff * k.overlap);
    const double kn = (4.0 / 3.0) * p.e_star * sqrt_rd;  // f_el = kn δ
    const double kt = 8.0 * p.g_star * sqrt_rd;
    constexpr double kTsuji = 1.8257418583505538;  // 2 sqrt(5/6)
    double cn = p.gamma_n, ct = p.gamma_t;
    if (p.beta > 0.0) {
      cn = kTsuji * p.beta * std::sqrt(2.0 * p.e_star * sqrt_rd * k.m_eff);
      ct = kTsuji * p.beta * std::sqrt(kt * k.m_eff);
    }
    double fn = kn * k.overlap - cn * vn;
    if (!p.allow_tensile && fn < 0.0) fn = 0.0;
    const Vec3 vt = k.v_rel - vn * n - cross(k.w_arm, k.del);
    [[maybe_unused]] const Vec3 shear_before = shear;
    if (update) {
      shear += dt * vt;
      shear -= dot(shear, n) * n;
    }
    Vec3 fs = -kt * shear - ct * vt;
    ContactForce out;
    coulomb_limit(shear, fs, vt, kt, ct, p.friction * std::fabs(fn));
    const double f_adhesion = adhesion_force(p.work_of_adhesion, k.r_eff);
    out.force = (fn - f_adhesion) * n + fs;
    out.tor = cross(n, fs);
    out.normal_force = fn - f_adhesion;
    out.rolling = rolling_torque(p.rolling_friction, k.r_eff, k.m_eff, fn, k.w_rel, dt);
    if constexpr (kEnergy) {
      out.normal_dissipated = -(fn - kn * k.overlap) * vn * dt;
      // The previous tangential force (previous_tangential_force) at the stiffness of the
      // previous overlap δ + v_n dt (the drift that brought the pair here moved it by v_rel dt;
      // the tangential part of that move changes the distance only at O(dt²)), in the cone of
      // the normal force rebuilt the same way. Zero if the pair was apart.
      const double overlap_before = k.overlap + vn * dt;
      Vec3 fs_before{};
      double kt_before = 0.0;
      if (overlap_before > 0.0) {
        const double sqrt_rd_before = std::sqrt(k.r_eff * overlap_before);
        kt_before = 8.0 * p.g_star * sqrt_rd_before;
        double cn_before = p.gamma_n, ct_before = p.gamma_t;
        if (p.beta > 0.0) {
          cn_before = kTsuji * p.beta * std::sqrt(2.0 * p.e_star * sqrt_rd_before * k.m_eff);
          ct_before = kTsuji * p.beta * std::sqrt(kt_before * k.m_eff);
        }
        double fn_before =
            (4.0 / 3.0) * p.e_star * sqrt_rd_before * overlap_before - cn_before * vn;
        if (!p.allow_tensile && fn_before < 0.0) fn_before = 0.0;
        fs_before = previous_tangential_force(shear_before, vt, kt_before, ct_before,
                                              p.friction * std::fabs(fn_before));
      }
      out.shear_dissipated =
          tangential_step_dissipation(fs_before, fs, vt, dt, 0.5 * kt_before * norm2(shear_before),
                                      0.5 * kt * norm2(shear)) -
          dot(out.rolling, k.w_rel) * dt;
      out.elastic_energy =
          0.4 * kn * k.overlap * k.overlap + 0.5 * kt * norm2(shear) - f_adhesion * k.overlap;
    }
    return out;
  }
};

// ---------------------------------------------------------------------------------------------
// linear spring-dashpot (Cundall & Strack 1979):
//   f_n = k_n δ - c_n v_n, c_n = 2 ζ sqrt(k_n m_eff), ζ = -ln e / sqrt(π² + ln² e),
//   f_t = -k_t ξ - c_t v_t, c_t = 2 ζ_t sqrt(k_t m_eff), |f_t| ≤ μ |f_n|.
// With allow_tensile the law may pull near the end of a contact and the restitution is exactly
// e = exp(-π ζ / sqrt(1 - ζ²)) for the contact-end criterion δ = 0; without it f_n is clipped at 0.
// Adhesion (work_of_adhesion > 0, adhesion_force) pulls on top of the clipped force.
struct LinearSpringDashpot {
  static constexpr std::string_view kName = "linear";
  static constexpr Arms kArms = Arms::kContactPoint;
  static constexpr bool kRolling = true;
  struct Params {
    double kn = 0, kt = 0;  // N/m
    double zeta_n = 0, zeta_t = 0;
    double friction = 0;
    bool allow_tensile = false;
    double rolling_friction = 0;  // μ_r, see rolling_torque
    double work_of_adhesion = 0;  // W (J/m²), see adhesion_force
  };

  template <bool kEnergy = true>
  CLINKER_LAW_INLINE static ContactForce compute(const Params& p, const ContactKinematics& k,
                                                 Vec3& shear, bool update, double dt) {
    const Vec3 n = k.rinv * k.del;
    const double vn = dot(k.v_rel, n);
    const double cn = 2.0 * p.zeta_n * std::sqrt(p.kn * k.m_eff);
    const double ct = 2.0 * p.zeta_t * std::sqrt(p.kt * k.m_eff);
    double fn = p.kn * k.overlap - cn * vn;
    if (!p.allow_tensile && fn < 0.0) fn = 0.0;
    const Vec3 vt = k.v_rel - vn * n - cross(k.w_arm, k.del);
    [[maybe_unused]] const Vec3 shear_before = shear;
    if (update) {
      shear += dt * vt;
      shear -= dot(shear, n) * n;
    }
    Vec3 fs = -p.kt * shear - ct * vt;
    ContactForce out;
    coulomb_limit(shear, fs, vt, p.kt, ct, p.friction * std::fabs(fn));
    const double f_adhesion = adhesion_force(p.work_of_adhesion, k.r_eff);
    out.force = (fn - f_adhesion) * n + fs;
    out.tor = cross(n, fs);
    out.normal_force = fn - f_adhesion;
    out.rolling = rolling_torque(p.rolling_friction, k.r_eff, k.m_eff, fn, k.w_rel, dt);
    if constexpr (kEnergy) {
      out.normal_dissipated = -(fn - p.kn * k.overlap) * vn * dt;
      // The tangential spring's energy is not elastic here (the law drops ξ when the pair
      // separates, so whatever it holds then is lost): the booking is the work of the whole
      // tangential force, by the trapezoid of its previous and present values as for
      // Hertz–Mindlin (tangential_step_dissipation, no spring term), since the one-sided
      // -f_t·v_t dt books ½ k_t |v_t|² dt² too much every sticking step (first order in dt over
      // a mill's resting contacts). The previous force: previous_tangential_force, in the cone
      // of the normal force at the previous overlap δ + v_n dt; zero if the pair was apart.
      const double overlap_before = k.overlap + vn * dt;
      Vec3 fs_before{};
      if (overlap_before > 0.0) {
        double fn_before = p.kn * overlap_before - cn * vn;
        if (!p.allow_tensile && fn_before < 0.0) fn_before = 0.0;
        fs_before = previous_tangential_force(shear_before, vt, p.kt, ct,
                                              p.friction * std::fabs(fn_before));
      }
      out.shear_dissipated = tangential_step_dissipation(fs_before, fs, vt, dt, 0.0, 0.0) -
                             dot(out.rolling, k.w_rel) * dt;
      out.elastic_energy = (0.5 * p.kn * k.overlap - f_adhesion) * k.overlap;
    }
    return out;
  }
};

// Damping ratio for a restitution coefficient e in (0, 1]: ζ = -ln e / sqrt(π² + ln² e).
inline double damping_ratio_for_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

// ---------------------------------------------------------------------------------------------
// The registry of contact laws (docs/dem.md, "Contact laws"; ARCHITECTURE.md, extension points).
// A law is a struct above (kName, kArms, kRolling, Params, compute) plus one LawId, one
// alternative of LawParams and one registry row. LawId is the alternative's index in LawParams.
enum class LawId : uint8_t { kLammpsHertzHistory = 0, kHertzMindlin = 1, kLinear = 2 };
inline constexpr int kLawCount = 3;

using LawParams =
    std::variant<LammpsHertzHistory::Params, HertzMindlin::Params, LinearSpringDashpot::Params>;

template <class L>
constexpr LawId law_id_of() {
  if constexpr (std::is_same_v<L, LammpsHertzHistory>) return LawId::kLammpsHertzHistory;
  if constexpr (std::is_same_v<L, HertzMindlin>) return LawId::kHertzMindlin;
  if constexpr (std::is_same_v<L, LinearSpringDashpot>) return LawId::kLinear;
}

// A contact model with one law for every pair of material ids: its parameters for every pair
// (row-major, n_materials × n_materials, symmetric). The force kernel is instantiated per law,
// so no call per contact is virtual.
template <class L>
struct LawTable {
  using Law = L;
  int n_materials = 1;
  std::vector<typename Law::Params> pair;  // [a * n_materials + b]
  const typename Law::Params& at(int a, int b) const { return pair[a * n_materials + b]; }
};

// One pair's law and its parameters in a table whose pairs use different laws. Only the
// parameters of `law` are used; the others stay default.
struct PairLaw {
  LawId law = LawId::kHertzMindlin;
  LammpsHertzHistory::Params lammps_hertz_history;
  HertzMindlin::Params hertz_mindlin;
  LinearSpringDashpot::Params linear;
  LawParams params() const;
};

// A contact model whose pairs use different laws (a mill: linear between balls, Hertz-Mindlin
// with clinker). The kernel looks each pair's law up in this table and switches on its id into
// the law's inlined code (force_kernels.h): no virtual call, one predictable branch per pair.
struct PairLawTable {
  int n_materials = 1;
  std::vector<PairLaw> pair;  // [a * n_materials + b]
  const PairLaw& at(int a, int b) const { return pair[a * n_materials + b]; }
};

using ContactModel = std::variant<LawTable<LammpsHertzHistory>, LawTable<HertzMindlin>,
                                  LawTable<LinearSpringDashpot>, PairLawTable>;

template <class Law>
ContactModel single_material(const typename Law::Params& p) {
  return LawTable<Law>{1, {p}};
}

// The model of `n_materials` materials with these parameters per pair ([a * n + b], each
// alternative naming its law). Pairs that all use one law give that law's LawTable (the kernel
// of a single-law run, bitwise as before per-pair laws existed); otherwise a PairLawTable.
// Throws ConfigError when the table is not n × n, or not symmetric in its laws.
ContactModel make_contact_model(int n_materials, const std::vector<LawParams>& pairs);
// The same as a PairLawTable even when every pair uses one law (tests compare the two kernels).
PairLawTable per_pair_table(const ContactModel& model);

int n_materials(const ContactModel& model);
LawId law_of(const ContactModel& model, int a, int b);
LawParams params_of(const ContactModel& model, int a, int b);

// Registry row: a law's name (and the other names it answers to), what it needs, whether it has
// rolling resistance, and its citation.
struct ContactLawInfo {
  std::string_view name;
  LawId id;
  std::string_view aliases;  // comma-separated; may be empty
  std::string_view parameters;
  bool rolling_resistance;
  std::string_view citation;
};
const std::vector<ContactLawInfo>& contact_law_registry();
const ContactLawInfo& contact_law_info(LawId id);
std::string_view law_name(LawId id);
// The law of this name or alias; throws ConfigError "<where> = "<name>": not a contact law;
// choices: ..." otherwise (`where` names the file and key).
LawId find_contact_law(std::string_view name, std::string_view where);
// "lammps_hertz_history", or, for a per-pair table, "per pair (hertz_mindlin, linear)".
std::string contact_law_name(const ContactModel& model);

}  // namespace clinker::dem
