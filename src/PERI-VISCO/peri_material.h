/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS: ordinary state-based peridynamics for
   laminated glass under impact (Wu, Wang, Huang, Xu, Compos. Struct. 2019).
------------------------------------------------------------------------- */

#ifndef LMP_PERI_MATERIAL_H
#define LMP_PERI_MATERIAL_H

#include <string>
#include <vector>

namespace LAMMPS_NS {
class LAMMPS;

namespace PeriVisco {

  // One term of a Prony series: modulus fraction g (of the instantaneous modulus) that relaxes
  // with time constant tau, G(t) = G (1 - sum g_k) + G sum g_k exp(-t / tau_k).
  struct PronyTerm {
    double fraction;
    double tau;
  };

  // Williams-Landel-Ferry shift: log10 a_T = -C1 (T - Tref) / (C2 + T - Tref); every tau_k is
  // multiplied by a_T, so a series measured at Tref is used at T.
  struct WLFShift {
    bool active = false;
    double c1 = 0.0, c2 = 0.0, t_ref = 0.0, temperature = 0.0;
    double shift_factor() const;
  };

  // The bond law of a material's particles (doc/design.md): the ordinary state-based LPS
  // material (Silling et al. 2007; the default), or the bond-based prototype microelastic
  // brittle material (PMB, Silling & Askari 2005; peri_pmb_law.h), elastic only
  enum BondLaw { LAW_LPS = 0, LAW_PMB };

  // A peridynamic material in SI units. Elastic constants are the instantaneous ones; the
  // long-term shear modulus is shear * (1 - sum of deviatoric Prony fractions).
  struct Material {
    std::string name;
    int law = LAW_LPS;    // BondLaw; a PMB material's shear modulus is 3 K / 5
    double density = 0.0;               // kg/m^3 (0: not given)
    double bulk = 0.0;                  // K, Pa
    double shear = 0.0;                 // G, Pa
    double horizon = 0.0;               // delta, m
    double critical_stretch_tension = 0.0;        // s0t (0: never breaks in tension)
    double critical_stretch_compression = 0.0;    // s0c (0: never breaks in compression)
    std::vector<PronyTerm> deviatoric_prony;
    std::vector<PronyTerm> volumetric_prony;
    WLFShift wlf;

    // raw inputs kept so that s0 from strength or G0 can be derived once all keywords are read
    double sigma_t = 0.0, sigma_c = 0.0, fracture_energy = 0.0;

    bool is_viscoelastic() const { return !deviatoric_prony.empty() || !volumetric_prony.empty(); }
    double youngs() const { return 9.0 * bulk * shear / (3.0 * bulk + shear); }
    double poisson() const { return (3.0 * bulk - 2.0 * shear) / (2.0 * (3.0 * bulk + shear)); }
    double p_wave_modulus() const { return bulk + 4.0 * shear / 3.0; }
    double long_term_shear() const { return shear * (1.0 - fraction_sum(deviatoric_prony)); }
    double long_term_bulk() const { return bulk * (1.0 - fraction_sum(volumetric_prony)); }
    static double fraction_sum(const std::vector<PronyTerm> &terms)
    {
      double s = 0.0;
      for (const auto &t : terms) s += t.fraction;
      return s;
    }
  };

  // Parses the keyword/value list shared by pair_coeff and material files into m.
  // 'where' prefixes every error message (e.g. "pair_coeff" or "file glass.peri line 4").
  // Returns false with 'message' set on the first bad keyword or value.
  bool parse_material_keywords(const std::vector<std::string> &words, Material &m,
                               std::string &message);

  // Checks ranges and derives the critical stretches; false with 'message' naming the value.
  // A material file may leave the horizon (a property of the discretisation) to the input.
  bool finalize_material(Material &m, std::string &message, bool need_horizon = true);

  // Reads every material of a material file (see doc/pair_peri_lps_visco.rst for the format).
  // Returns false with 'message' = "<file>:<line>: <what>" on the first error.
  bool read_material_file(const std::string &text, const std::string &filename,
                          std::vector<Material> &materials, std::string &message);

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
