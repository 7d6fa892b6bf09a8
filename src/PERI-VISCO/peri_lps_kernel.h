/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The small pieces that the ordinary state-based bond loop of PairPeriLPSVisco is made of:
   influence function, partial-volume factor, failure rule, short-range contact and the
   exponential back-extension update. Each is a few lines with the equation it implements,
   so that a new law or rule is a new piece, not a new copy of the loop.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_LPS_KERNEL_H
#define LMP_PERI_LPS_KERNEL_H

#include <cmath>
#include <limits>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  // omega(r0) = 1 / r0, the influence function of LAMMPS peri/lps and peri/ves
  inline double influence(double r0) { return 1.0 / r0; }

  // extension e = r - r0; below 2.2204e-16 m it is taken as zero, as LAMMPS's PERI styles do,
  // so that rigidly moving material carries no round-off forces (units are SI: metres)
  inline double bond_extension(double r, double r0)
  {
    const double e = r - r0;
    const double magnitude = std::fabs(e);
    return (magnitude < 2.2204e-16) ? 0.0 : e;
  }

  // 1 / r, and 0 for particles at the same place (no direction, no force); written with
  // selects instead of a branch, so that a loop of it can be a SIMD loop
  inline double inverse_or_zero(double r)
  {
    const bool positive = r > 0.0;
    return (positive ? 1.0 : 0.0) / (positive ? r : 1.0);
  }

  // beta_ij: fraction of the partner's volume inside the horizon, LAMMPS's linear ramp over
  // the last half lattice spacing (its "vfrac_scale"; Parks et al., Peridynamics with LAMMPS)
  inline double partial_volume_factor(double r0, double horizon, double half_lc)
  {
    if (std::fabs(r0 - horizon) <= half_lc)
      return (-1.0 / (2.0 * half_lc)) * r0 + (1.0 + (horizon - half_lc) / (2.0 * half_lc));
    return 1.0;
  }

  // Tensile/compressive critical stretch (MODEL.md, Bond failure): the bond breaks for good
  // when s > s0t or s < -s0c; a limit that is not given is infinite.
  struct TensionCompressionFailure {
    double critical_stretch_tension = std::numeric_limits<double>::infinity();
    double critical_stretch_compression = std::numeric_limits<double>::infinity();
    // 0: intact, 1: broken in tension, 2: broken in compression
    int check(double stretch) const
    {
      if (stretch > critical_stretch_tension) return 1;
      if (stretch < -critical_stretch_compression) return 2;
      return 0;
    }
    // the same for extension e of a bond of reference length r0 > 0, with the division
    // e / r0 (LAMMPS's stretch, kept for equal results) only for bonds near a threshold: the
    // factor 0.999 leaves room for the rounding of s r0
    int check(double e, double r0) const
    {
      if (e > 0.999 * critical_stretch_tension * r0 || e < -0.999 * critical_stretch_compression * r0)
        return check(e / r0);
      return 0;
    }
  };

  // Short-range contact between any two particles closer than d = min(0.9 r0_ref, 1.35 lc),
  // with the spring constant of the bond-based theory, 18 K / (pi delta^4), times 15
  // (Silling, EMU theory manual, 2005; the form of LAMMPS peri/lps). Returns the force density
  // coefficient c so that particle i gets c * V_j * (x_i - x_j) / r.
  // 15 x 18 K / (pi delta^4): the bond-based micromodulus times 15, the stiffness of the
  // short-range contact force (used by the pair style and, as a rigid wall, by fix peri/impactor)
  inline double short_range_stiffness(double bulk, double horizon)
  {
    const double d2 = horizon * horizon;
    return 15.0 * 18.0 * bulk / (3.14159265358979323846 * d2 * d2);
  }

  struct ShortRangeContact {
    double stiffness;    // 15 * 18 K / (pi delta^4)
    double horizon;
    double coefficient(double r, double d_contact) const
    {
      return -stiffness * (r - d_contact) / horizon / r;
    }
  };

  // beta(x) = 1 - (1 - exp(-x)) / x with x = dt / tau, written so that it keeps its digits
  // for x -> 0 (series) and tends to 1 for x -> infinity.
  inline double ramp_factor(double x)
  {
    if (x < 0.1) {
      // x/2 - x^2/6 + x^3/24 - ... = sum_n (-1)^n x^(n+1) / (n+2)!, 11 terms: 1e-19 at x = 0.1
      double term = x / 2.0, sum = 0.0;
      for (int n = 0; n < 11; n++) {
        sum += term;
        term *= -x / (n + 3);
      }
      return sum;
    }
    return (x + std::expm1(-x)) / x;
  }

  // Exact update of a back extension eb (d eb/dt = (ed - eb) / tau) over one step in which
  // the deviatoric extension goes linearly from ed_old to ed_new (Mitchell 2011, Eq. 21;
  // LAMMPS peri/ves; Peridigm Viscoelastic):
  //   eb_new = ed_old (1 - decay) + eb_old decay + beta (ed_new - ed_old),  decay = exp(-dt/tau)
  // 'relaxed' = 1 - decay is computed with expm1 so that it keeps its digits for dt << tau.
  struct RelaxationStep {
    double decay = 1.0;
    double relaxed = 0.0;
    double beta = 0.0;
    void set(double dt, double tau)
    {
      const double x = dt / tau;
      relaxed = -std::expm1(-x);
      decay = 1.0 - relaxed;
      beta = ramp_factor(x);
    }
    double advance(double ed_old, double ed_new, double eb_old) const
    {
      return eb_old + relaxed * (ed_old - eb_old) + beta * (ed_new - ed_old);
    }
  };

  // The deviatoric Prony series of one end of a bond: n terms with moduli G_k and their
  // relaxation steps, the long-term shear modulus G_inf = G (1 - sum_k lambda_k)
  struct DeviatoricHalf {
    int n = 0;
    const RelaxationStep *step = nullptr;
    const double *modulus = nullptr;
    double long_term_shear = 0.0;

    // One half of a bond's history hs = [ed_old, eb_1 .. eb_n]: advanced to the deviatoric
    // extension ed when 'advance' (Mitchell 2011, Eq. 21), ed kept as the next ed_old; returns
    // sum_k G_k eb_k. The dashpots' work, trapezoidal in time and times 'scale' (15 w / m of
    // the half; 0 where another process or end counts it, or where the work is not tallied:
    // then not formed), is added to 'dissipated', which the caller keeps in a local variable
    // (a register, not a store and reload per bond)
    double advance(double *hs, double ed, bool advance, double scale, double &dissipated) const
    {
      double relaxed = 0.0;
      const double ed_old = hs[0];
      for (int k = 0; k < n; k++) {
        if (advance)
          hs[1 + k] = advanced_term(step[k], modulus[k], ed_old, ed, hs[1 + k], scale, dissipated);
        relaxed += modulus[k] * hs[1 + k];
      }
      hs[0] = ed;
      return relaxed;
    }
    // one term's back extension eb over the step, its dashpot's work (trapezoidal in time, times
    // 'scale') added to 'dissipated'
    static double advanced_term(const RelaxationStep &step, double modulus, double ed_old,
                                double ed, double eb, double scale, double &dissipated)
    {
      const double eb_new = step.advance(ed_old, ed, eb);
      if (scale != 0.0)
        dissipated += modulus * scale * 0.5 * ((ed_old - eb) + (ed - eb_new)) * (eb_new - eb);
      return eb_new;
    }
    // The surface correction's sum of this half's back extensions after the step,
    // sum_k G_k eb_k' (peri_surface_correction.h), before the step's ed is known: advance() is
    // linear in ed, eb_k' = eb_k + relaxed_k (ed_old - eb_k) + beta_k (ed - ed_old), so
    //   sum_k G_k eb_k' = back_sum_before(hs) + back_rate() ed,
    //   back_sum_before = sum_k G_k (1 - relaxed_k) eb_k + [sum_k G_k (relaxed_k - beta_k)] ed_old,
    //   back_rate = sum_k G_k beta_k,
    // from hs = [ed_old, eb_1 .. eb_n] before the step; the history held (not 'advance'):
    // sum_k G_k eb_k and 0. The factors are the step's, per type (set_back_weights), not
    // formed per bond
    const double *back_weight = nullptr;    // G_k (1 - relaxed_k)
    double old_weight = 0.0;                // sum_k G_k (relaxed_k - beta_k)
    double rate = 0.0;                      // sum_k G_k beta_k
    // the factors above from the steps and moduli, into 'weights' (kept by the caller)
    void set_back_weights(std::vector<double> &weights)
    {
      weights.assign(n, 0.0);
      old_weight = rate = 0.0;
      for (int k = 0; k < n; k++) {
        weights[k] = modulus[k] * (1.0 - step[k].relaxed);
        old_weight += modulus[k] * (step[k].relaxed - step[k].beta);
        rate += modulus[k] * step[k].beta;
      }
      back_weight = weights.data();
    }
    double back_sum_before(const double *hs, bool advance) const
    {
      double sum = 0.0;
      if (!advance) {
        for (int k = 0; k < n; k++) sum += modulus[k] * hs[1 + k];
        return sum;
      }
      sum = old_weight * hs[0];
      for (int k = 0; k < n; k++) sum += back_weight[k] * hs[1 + k];
      return sum;
    }
    double back_rate(bool advance) const { return advance ? rate : 0.0; }
    // the modulus G_1 of a series of one term (the standard linear solid of the paper), 0 for
    // an elastic half or a longer series
    double single_modulus = 0.0;
    // deviatoric strain energy of the half per 7.5 w / m (Silling et al. 2007, Eq. 95):
    // G_inf ed^2 + sum_k G_k (ed - eb_k)^2; hs = nullptr: no history (elastic)
    double energy(const double *hs, double ed) const
    {
      double energy = long_term_shear * ed * ed;
      for (int k = 0; hs && k < n; k++) energy += modulus[k] * (ed - hs[1 + k]) * (ed - hs[1 + k]);
      return energy;
    }
    // the same for a series of at most one term with back extension eb
    double energy_one_term(double ed, double eb) const
    {
      return long_term_shear * ed * ed + single_modulus * (ed - eb) * (ed - eb);
    }
  };

  // One Prony term whose relaxation time all viscoelastic materials share (the paper's PVB,
  // next to elastic glass): the update of RelaxationStep is linear in the deviatoric extension,
  // so the back extension of a half, with ed = e - theta_i r0 / 3, splits exactly into one of the
  // bond and one of the particle,
  //   eb_i = eb(e) - r0 thb_i,  eb(e) = the back extension the bond's extension e would have,
  //   thb_i = the back value of theta_i / 3 (the same update, per particle),
  // and the two halves' force states t_i + t_j (Silling et al. 2007, Eq. 96 with the Prony
  // split of Mitchell 2011) become one expression in per-particle coefficients:
  //   t_i + t_j = r0 (A_i + A_j) + (b_i + b_j) e - (g_i + g_j) eb,
  //   A = 3 p / m - b theta / 3 + g thb,  b = 15 G / m,  g = 15 G_1 / m  (g = 0: elastic).
  // A bond keeps [e_old, eb] (the same at both ends) instead of both halves' [ed_old, eb_i],
  // and a bond without history (g = 0, thb = 0) uses the same expression without eb.
  // Per particle, what the force pass gathers of a bond's ends (A, b, g and the coefficient C
  // of folded_bond_energy_from_force: 32 bytes, two particles per cache line) and the rest
  // (theta / 3, 1 / m, 3 p / m, thb)
  enum BondEndCoefficient {
    SUM_TERM = 0,
    SHEAR_TERM,
    BACK_TERM,
    BACK_ENERGY_TERM,
    BOND_END_COEFFICIENTS
  };
  enum ParticleCoefficient { THETA3 = 0, INV_M, BULK_TERM, THETA3_BACK, PARTICLE_COEFFICIENTS };
  inline double bond_force_state(double r0, double e, const double *ci, const double *cj)
  {
    return r0 * (ci[SUM_TERM] + cj[SUM_TERM]) + (ci[SHEAR_TERM] + cj[SHEAR_TERM]) * e;
  }
  inline double bond_force_state(double r0, double e, double eb, const double *ci,
                                 const double *cj)
  {
    return bond_force_state(r0, e, ci, cj) - (ci[BACK_TERM] + cj[BACK_TERM]) * eb;
  }
  // The dashpot's work of one half over the step (DeviatoricHalf::advanced_term's trapezoid,
  // 7.5 G_1 w / m [(ed_old - eb_old) + (ed - eb)] (eb - eb_old)), in the same split: per bond
  // X = (e_old - eb_old) + (e - eb), Y = eb - eb_old; per particle Xp and Yp of theta / 3 and
  // thb, and K = 7.5 G_1 / m
  enum DashpotCoefficient { DASHPOT_X = 0, DASHPOT_Y, DASHPOT_K, DASHPOT_COEFFICIENTS = 4 };
  inline double dashpot_work(double r0, double x, double y, double weight, const double *d)
  {
    return d[DASHPOT_K] * weight * (x - r0 * d[DASHPOT_X]) * (y - r0 * d[DASHPOT_Y]);
  }
  // The same work summed over a particle's bonds, w (x - r0 Xp) (y - r0 Yp) expanded, so that
  // the bond's part is summed where x and y are formed (the dilatation pass, before Xp and Yp
  // are known): sums of w x y, w r0 y, w r0 x and w r0^2 per particle. The last moves only
  // when a bond breaks: it is kept per particle, not summed each step (add_dashpot adds the
  // other three)
  enum DashpotSum { SUM_XY = 0, SUM_R0_Y, SUM_R0_X, SUM_R0_R0, DASHPOT_SUMS };
  inline void add_dashpot(double *sum, double weight, double r0, double x, double y)
  {
    sum[SUM_XY] += weight * (x * y);
    sum[SUM_R0_Y] += weight * (r0 * y);
    sum[SUM_R0_X] += weight * (r0 * x);
  }
  inline double dashpot_work(const double *sum, const double *d)
  {
    return d[DASHPOT_K] *
        ((sum[SUM_XY] - d[DASHPOT_X] * sum[SUM_R0_Y]) -
         d[DASHPOT_Y] * (sum[SUM_R0_X] - d[DASHPOT_X] * sum[SUM_R0_R0]));
  }

  // one bond's virial, fpair times the outer product of its bond vector (the order of
  // Pair::v_tally: xx, yy, zz, xy, xz, yz), added to a particle's partial sums
  inline void add_bond_virial(double *virial, double delx, double dely, double delz, double fpair)
  {
    virial[0] += delx * delx * fpair;
    virial[1] += dely * dely * fpair;
    virial[2] += delz * delz * fpair;
    virial[3] += delx * dely * fpair;
    virial[4] += delx * delz * fpair;
    virial[5] += dely * delz * fpair;
  }

  // The global virial of the pair list's bonds from the forces they leave, in the form of
  // Pair::virial_fdotr_compute(): for pair forces F_ij = -F_ji, the sum over bonds of
  // del (x) F_ij is the sum over particles of (x_i - c) (x) F_i, for any point c (near the
  // particles, for fewer digits lost). So a tallied step's bond loop adds nothing per bond with
  // a local partner, and one pass over the particles after it adds their forces' part
  // (add_force_virial). A bond with a ghost partner, whose owner adds the other end's force,
  // leaves F_i at x_i here where its virial is half of del (x) F_i (ev_tally's share of a pair
  // with a ghost): add_ghost_bond_virial adds the difference, (del / 2 - (x_i - c)) (x) F_i,
  // with F_i = fpair del. The order of components is that of Pair::virial_fdotr_compute.
  // a particle's part of that sum: its arm x_i - c and the force F = f V its bonds left on it
  // (its six components 'stride' apart: a lane's sums among eight lanes', LatticeBonds)
  inline void add_force_virial(double *virial, const double *arm, const double *force,
                               int stride = 1)
  {
    virial[0 * stride] += arm[0] * force[0];
    virial[1 * stride] += arm[1] * force[1];
    virial[2 * stride] += arm[2] * force[2];
    virial[3 * stride] += arm[0] * force[1];
    virial[4 * stride] += arm[0] * force[2];
    virial[5 * stride] += arm[1] * force[2];
  }
  inline void add_ghost_bond_virial(double *virial, const double *arm_i, double delx,
                                    double dely, double delz, double fpair, int stride = 1)
  {
    const double arm[3] = {0.5 * delx - arm_i[0], 0.5 * dely - arm_i[1], 0.5 * delz - arm_i[2]};
    const double force[3] = {delx * fpair, dely * fpair, delz * fpair};
    add_force_virial(virial, arm, force, stride);
  }

  // An elastic particle's strain energy from its bonds' force states. W_i is a homogeneous
  // quadratic in the extensions of i's bonds (Silling et al. 2007, Eqs. 89-95: theta is linear
  // in them), so by Euler's theorem 2 W_i = sum_b e_b dW_i / de_b. The half of a bond's force
  // state that is i's, t_i = r0 A_i + b_i e (bond_force_state), is that derivative over w_b
  // but for a term that vanishes while the family is whole: with m_i the reference weighted
  // volume and S_i = sum w r0^2 over i's intact bonds, sum_k w ed_k r0_k = theta / 3 (m_i - S_i),
  //   W_i = 1/2 sum_b w_b e_b t_i - (b_i / 2) (theta_i / 3)^2 (m_i - S_i)
  // (the bond-based PMB law: theta / 3 = 0, A = 0). So the bond loop, which forms t, sums
  // w e t over the halves (bond_energy_from_force), and each particle adds the second term
  // (family_energy_term): no pass over the bonds of its own for the energy.
  //
  // The same with the split history folded into the extensions (fold f = G_1 / G at both ends
  // of a bond with history, e' = e - f eb the list's extension, t_i = r0 A_i + b_i e'): a half's
  // deviatoric energy (b / 2) [(1 - f) ed^2 + f (ed - eb_i)^2] is, with eb_i = eb - r0 thb,
  //   (b / 2) [(e' - r0 tau')^2 + f (1 - f) eb_i^2],  tau' = theta / 3 - f thb,
  // a quadratic in e' of the elastic form plus one in eb. The first follows from t as above,
  // the second needs eb per bond (folded_bond_energy_from_force) and per particle, with
  // S_b = sum w r0^2 over i's intact bonds with history,
  //   W_i = 1/2 sum_b w (e' t_i + eb (f (1 - f) b_i eb + r0 C_i))
  //         - (b_i / 2) tau' (m_i theta_i / 3 - tau' S_i) + (b_i / 2) f (1 - f) thb^2 S_b
  //         + (W_vol,i - p_i theta_i / 2),
  //   C_i = f (3 p_i / m_i + b_i tau' - 2 (1 - f) b_i thb)   (BACK_ENERGY_TERM),
  // the last term 0 but for volumetric Prony terms (volumetric_energy_term). f = 0, thb = 0:
  // the elastic form. Checked against the per-particle sums of DeviatoricEnergySum in the tests
  inline double bond_energy_from_force(double r0, double e, double t, const double *ci,
                                       double weight_i, double weight_j)
  {
    // j's half t - t_i; weight_j 0 for a ghost j, whose owner takes its half
    const double t_i = r0 * ci[SUM_TERM] + ci[SHEAR_TERM] * e;
    return e * (weight_i * t_i + weight_j * (t - t_i));
  }
  // the same for a bond whose eb is folded into e: with its eb part (fold_product = f (1 - f)),
  // one value, so that a loop summing it adds once per bond (its sum's latency is the loop's)
  inline double folded_bond_energy_from_force(double r0, double e, double eb, double t,
                                              const double *ci, const double *cj,
                                              double fold_product, double weight_i,
                                              double weight_j)
  {
    const double t_i = r0 * ci[SUM_TERM] + ci[SHEAR_TERM] * e;
    const double back_i = fold_product * ci[SHEAR_TERM] * eb + r0 * ci[BACK_ENERGY_TERM];
    const double back_j = fold_product * cj[SHEAR_TERM] * eb + r0 * cj[BACK_ENERGY_TERM];
    return weight_i * (e * t_i + eb * back_i) + weight_j * (e * (t - t_i) + eb * back_j);
  }
  // Both for a bond whose halves have the same weight w (equal volumes): w e t, and with the
  // eb part w (e t + eb (f (1 - f) (b_i + b_j) eb + r0 (C_i + C_j))), half the arithmetic. A
  // bond with a ghost partner, which its owner lists too, then counts half of both halves at
  // each end (as LAMMPS's ev_tally does for a pair with a ghost) in place of its own half
  inline double bond_energy_from_force(double e, double t, double weight)
  {
    return weight * (e * t);
  }
  inline double folded_bond_energy_from_force(double r0, double e, double eb, double t,
                                              const double *ci, const double *cj,
                                              double fold_product, double weight)
  {
    const double shear = ci[SHEAR_TERM] + cj[SHEAR_TERM];
    const double back =
        fold_product * shear * eb + r0 * (ci[BACK_ENERGY_TERM] + cj[BACK_ENERGY_TERM]);
    return weight * (e * t + eb * back);
  }
  inline double back_energy_coefficient(double fold, double bulk_term, double shear_term,
                                        double theta3, double back_theta3)
  {
    const double folded_theta3 = theta3 - fold * back_theta3;
    return fold *
        (bulk_term + shear_term * folded_theta3 - 2.0 * (1.0 - fold) * shear_term * back_theta3);
  }
  inline double family_energy_term(double shear_term, double theta3, double back_theta3,
                                   double fold, double m, double sum_r0_sq,
                                   double sum_r0_sq_back)
  {
    const double folded_theta3 = theta3 - fold * back_theta3;
    return -0.5 * shear_term * folded_theta3 * (m * theta3 - folded_theta3 * sum_r0_sq) +
        0.5 * shear_term * fold * (1.0 - fold) * back_theta3 * back_theta3 * sum_r0_sq_back;
  }
  // one volumetric Prony term's part of W_vol - p theta / 2, with W_vol = K_inf theta^2 / 2 +
  // sum_k K_k (theta - thb_k)^2 / 2 and p = K theta - sum_k K_k thb_k: K_k thb_k (thb_k - theta) / 2
  inline double volumetric_energy_term(double modulus, double back_theta, double theta)
  {
    return 0.5 * modulus * back_theta * (back_theta - theta);
  }

  // The deviatoric strain energy of one particle's halves of its bonds (Silling et al. 2007,
  // Eq. 95, with the Prony split: 7.5 w / m [G_inf ed^2 + G_1 (ed - eb_i)^2] per half, as
  // DeviatoricHalf::energy_one_term), summed over the bonds in the same way as the dashpots'
  // work: with ed = e - r0 theta / 3 and ed - eb_i = (e - eb) - r0 (theta / 3 - thb),
  //   sum w ed^2 = sum w e^2 - 2 (theta / 3) sum w r0 e + (theta / 3)^2 sum w r0^2,
  // and the same in d = e - eb and theta / 3 - thb over the bonds with the split history. So
  // the dilatation pass, where e and eb are formed and theta is not yet known, sums the bonds'
  // parts per particle (to both ends of a bond: the first three, per step), and the particle's
  // energy follows from them once theta is known (sum w r0 e is theta's own sum, the sums of
  // w r0^2 move only when a bond breaks): on the steps that tally energy, the bond loop
  // computes no energy of the pair list's elastic or split bonds.
  enum DeviatoricEnergySum {
    ENERGY_R0_E = 0,      // sum w r0 e (theta's own sum)
    ENERGY_E_E,           // sum w e^2
    ENERGY_D_D,           // sum w d^2, d = e - eb, over the bonds with the split history
    ENERGY_R0_D,          // sum w r0 d over those
    ENERGY_R0_R0,         // sum w r0^2
    ENERGY_R0_R0_BACK,    // sum w r0^2 over the bonds with the split history
    // a row of 64 bytes, one cache line: the dilatation pass adds to a partner's first four
    DEVIATORIC_ENERGY_SUMS = 8
  };
  inline double deviatoric_energy(const double *sum, double theta3, double back_theta3,
                                  double long_term_shear, double single_modulus, double inv_m)
  {
    const double q = theta3 - back_theta3;
    const double elastic =
        sum[ENERGY_E_E] - theta3 * (2.0 * sum[ENERGY_R0_E] - theta3 * sum[ENERGY_R0_R0]);
    const double back = sum[ENERGY_D_D] - q * (2.0 * sum[ENERGY_R0_D] - q * sum[ENERGY_R0_R0_BACK]);
    return 7.5 * inv_m * (long_term_shear * elastic + single_modulus * back);
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
