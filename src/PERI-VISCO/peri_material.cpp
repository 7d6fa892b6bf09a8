/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The material parser is plain C++ with no LAMMPS calls, so that the same code serves
   pair_coeff, material files and the fuzz target; the pair style turns its messages into
   LAMMPS errors.
------------------------------------------------------------------------- */

#include "peri_material.h"

#include "peri_pmb_law.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace LAMMPS_NS {
namespace PeriVisco {

double WLFShift::shift_factor() const
{
  if (!active) return 1.0;
  const double dt = temperature - t_ref;
  return std::pow(10.0, -c1 * dt / (c2 + dt));
}

// a finite number that uses the whole word
static bool to_number(const std::string &word, double &value)
{
  if (word.empty()) return false;
  const char *begin = word.c_str();
  char *end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || errno == ERANGE) return false;
  return std::isfinite(value);
}

bool parse_material_keywords(const std::vector<std::string> &words, Material &m,
                             std::string &message)
{
  bool has_ks = false, has_enu = false, has_shear = false;
  double youngs = 0.0, poisson = 0.0;
  bool has_lambda = false, has_tau = false;
  double lambda = 0.0, tau = 0.0;
  int tension_specs = 0, compression_specs = 0;
  bool unbreakable = false;

  const size_t n = words.size();
  size_t i = 0;
  // reads the next 'count' values after keyword words[i]
  auto values = [&](size_t count, double *out) -> bool {
    if (i + count >= n) {
      message = "keyword '" + words[i] + "' needs " + std::to_string(count) + " value" +
          (count > 1 ? "s" : "");
      return false;
    }
    for (size_t k = 0; k < count; ++k) {
      if (!to_number(words[i + 1 + k], out[k])) {
        message = "keyword '" + words[i] + "': '" + words[i + 1 + k] + "' is not a number";
        return false;
      }
    }
    return true;
  };

  while (i < n) {
    const std::string &key = words[i];
    double v[4];
    size_t used = 1;
    if (key == "density") {
      if (!values(1, v)) return false;
      m.density = v[0];
      used = 2;
    } else if (key == "bulk" || key == "shear") {
      if (!values(1, v)) return false;
      (key == "bulk" ? m.bulk : m.shear) = v[0];
      has_ks = true;
      if (key == "shear") has_shear = true;
      used = 2;
    } else if (key == "youngs" || key == "E") {
      if (!values(1, v)) return false;
      youngs = v[0];
      has_enu = true;
      used = 2;
    } else if (key == "poisson" || key == "nu") {
      if (!values(1, v)) return false;
      poisson = v[0];
      has_enu = true;
      used = 2;
    } else if (key == "horizon") {
      if (!values(1, v)) return false;
      m.horizon = v[0];
      used = 2;
    } else if (key == "s0t" || key == "sigma_t" || key == "G0") {
      if (!values(1, v)) return false;
      if (key == "s0t") m.critical_stretch_tension = v[0];
      else if (key == "sigma_t") m.sigma_t = v[0];
      else m.fracture_energy = v[0];
      if (v[0] <= 0.0) {
        message = "'" + key + "' must be > 0, got " + words[i + 1];
        return false;
      }
      ++tension_specs;
      used = 2;
    } else if (key == "s0c" || key == "sigma_c") {
      if (!values(1, v)) return false;
      if (key == "s0c") m.critical_stretch_compression = v[0];
      else m.sigma_c = v[0];
      if (v[0] <= 0.0) {
        message = "'" + key + "' must be > 0, got " + words[i + 1];
        return false;
      }
      ++compression_specs;
      used = 2;
    } else if (key == "law") {
      if (i + 1 >= n) {
        message = "keyword 'law' needs a value (lps or pmb)";
        return false;
      }
      if (words[i + 1] == "lps") m.law = LAW_LPS;
      else if (words[i + 1] == "pmb") m.law = LAW_PMB;
      else {
        message = "keyword 'law': '" + words[i + 1] + "' is not lps or pmb";
        return false;
      }
      used = 2;
    } else if (key == "unbreakable") {
      unbreakable = true;
    } else if (key == "lambda") {
      if (!values(1, v)) return false;
      lambda = v[0];
      has_lambda = true;
      used = 2;
    } else if (key == "tau") {
      if (!values(1, v)) return false;
      tau = v[0];
      has_tau = true;
      used = 2;
    } else if (key == "prony" || key == "prony_bulk") {
      if (!values(2, v)) return false;
      if (v[0] < 0.0 || v[0] > 1.0) {
        message = "'" + key + "' fraction must be in [0, 1], got " + words[i + 1];
        return false;
      }
      if (v[1] <= 0.0) {
        message = "'" + key + "' tau must be > 0, got " + words[i + 2];
        return false;
      }
      (key == "prony" ? m.deviatoric_prony : m.volumetric_prony).push_back({v[0], v[1]});
      used = 3;
    } else if (key == "wlf") {
      if (!values(4, v)) return false;
      m.wlf.active = true;
      m.wlf.c1 = v[0];
      m.wlf.c2 = v[1];
      m.wlf.t_ref = v[2];
      m.wlf.temperature = v[3];
      if (v[1] + v[3] - v[2] <= 0.0) {
        message = "'wlf': C2 + T - Tref must be > 0";
        return false;
      }
      used = 5;
    } else {
      message = "unknown keyword '" + key + "'";
      return false;
    }
    i += used;
  }

  if (has_ks && has_enu) {
    message = "give either 'bulk'/'shear' or 'youngs'/'poisson', not both";
    return false;
  }
  if (m.law == LAW_PMB) {
    // a bond-based material has Poisson's ratio 1/4: its shear modulus follows from K
    if (has_shear) {
      message = "'law pmb': a bond-based material's shear modulus is 3 K / 5 (Poisson's ratio "
                "1/4), give 'bulk' without 'shear'";
      return false;
    }
    if (has_enu && poisson != 0.25) {
      message = "'law pmb': a bond-based material has Poisson's ratio 1/4, got " +
          std::to_string(poisson);
      return false;
    }
    if (has_lambda || !m.deviatoric_prony.empty() || !m.volumetric_prony.empty()) {
      message = "'law pmb' is elastic: no Prony terms ('lambda'/'tau', 'prony', 'prony_bulk')";
      return false;
    }
  }
  if (has_enu) {
    if (!(poisson > -1.0 && poisson < 0.5)) {
      message = "'poisson' must be in (-1, 0.5), got " + std::to_string(poisson);
      return false;
    }
    if (youngs <= 0.0) {
      message = "'youngs' must be > 0, got " + std::to_string(youngs);
      return false;
    }
    m.bulk = youngs / (3.0 * (1.0 - 2.0 * poisson));
    m.shear = youngs / (2.0 * (1.0 + poisson));
  }
  if (has_lambda != has_tau) {
    message = "'lambda' and 'tau' go together (Mitchell's standard linear solid)";
    return false;
  }
  if (has_lambda) {
    if (lambda < 0.0 || lambda > 1.0) {
      message = "'lambda' must be in [0, 1], got " + std::to_string(lambda);
      return false;
    }
    if (tau <= 0.0) {
      message = "'tau' must be > 0, got " + std::to_string(tau);
      return false;
    }
    m.deviatoric_prony.push_back({lambda, tau});
  }
  if (tension_specs > 1) {
    message = "give only one of 's0t', 'sigma_t', 'G0'";
    return false;
  }
  if (compression_specs > 1) {
    message = "give only one of 's0c', 'sigma_c'";
    return false;
  }
  if (unbreakable && (tension_specs || compression_specs)) {
    message = "'unbreakable' cannot be combined with a critical stretch";
    return false;
  }
  return true;
}

bool finalize_material(Material &m, std::string &message, bool need_horizon)
{
  std::ostringstream out;
  if (m.law == LAW_PMB) m.shear = pmb_shear_modulus(m.bulk);
  if (!(m.bulk > 0.0)) {
    out << "bulk modulus must be > 0, got " << m.bulk;
  } else if (!(m.shear > 0.0)) {
    out << "shear modulus must be > 0, got " << m.shear;
  } else if (m.horizon < 0.0 || (need_horizon && !(m.horizon > 0.0))) {
    out << "'horizon' must be given and > 0, got " << m.horizon;
  } else if (m.density < 0.0) {
    out << "'density' must be > 0, got " << m.density;
  } else {
    const double nu = m.poisson();
    if (!(nu > -1.0 && nu < 0.5)) out << "Poisson's ratio from bulk/shear is " << nu;
  }
  double sum = 0.0;
  for (const auto &t : m.deviatoric_prony) sum += t.fraction;
  if (out.tellp() == 0 && sum > 1.0 + 1e-12)
    out << "deviatoric Prony fractions add up to " << sum << " > 1";
  sum = 0.0;
  for (const auto &t : m.volumetric_prony) sum += t.fraction;
  if (out.tellp() == 0 && sum > 1.0 + 1e-12)
    out << "volumetric Prony fractions add up to " << sum << " > 1";
  if (out.tellp() != 0) {
    message = out.str();
    return false;
  }

  // paper Eq. 22: s0 = sigma / E
  if (m.sigma_t > 0.0) m.critical_stretch_tension = m.sigma_t / m.youngs();
  if (m.sigma_c > 0.0) m.critical_stretch_compression = m.sigma_c / m.youngs();
  // bond-based critical stretch from the fracture energy (Silling & Askari 2005)
  if (m.law == LAW_PMB && m.fracture_energy > 0.0 && m.horizon > 0.0) {
    m.critical_stretch_tension = pmb_critical_stretch(m.fracture_energy, m.bulk, m.horizon);
    return true;
  }
  // ordinary state-based critical stretch from the fracture energy (Madenci & Oterkus 2014):
  // s0 = sqrt(G0 / ((3 G + (3/4)^4 (K - 5 G / 3)) delta))
  if (m.fracture_energy > 0.0 && m.horizon > 0.0) {
    const double k = m.bulk, g = m.shear;
    const double denom = (3.0 * g + std::pow(0.75, 4) * (k - 5.0 * g / 3.0)) * m.horizon;
    if (!(denom > 0.0)) {
      message = "'G0' cannot be used: 3G + (3/4)^4 (K - 5G/3) <= 0 for these moduli";
      return false;
    }
    m.critical_stretch_tension = std::sqrt(m.fracture_energy / denom);
  }
  return true;
}

// splits a line into words, dropping a '#' comment
static std::vector<std::string> split_words(const std::string &line)
{
  std::vector<std::string> words;
  std::string clean = line.substr(0, line.find('#'));
  std::istringstream in(clean);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

bool read_material_file(const std::string &text, const std::string &filename,
                        std::vector<Material> &materials, std::string &message)
{
  // Format: one material per logical line, "name keyword value ...", with a trailing '&'
  // continuing a line; '#' starts a comment. Units are SI.
  std::istringstream in(text);
  std::string line;
  int lineno = 0, first_line = 0;
  std::vector<std::string> pending;
  auto flush = [&]() -> bool {
    if (pending.empty()) return true;
    Material m;
    m.name = pending[0];
    for (const auto &other : materials) {
      if (other.name == m.name) {
        message = filename + ":" + std::to_string(first_line) + ": material '" + m.name +
            "' is defined twice";
        return false;
      }
    }
    std::vector<std::string> keys(pending.begin() + 1, pending.end());
    std::string what;
    if (!parse_material_keywords(keys, m, what) || !finalize_material(m, what, false)) {
      message = filename + ":" + std::to_string(first_line) + ": material '" + m.name + "': " +
          what;
      return false;
    }
    if (m.density <= 0.0) {
      message = filename + ":" + std::to_string(first_line) + ": material '" + m.name +
          "': 'density' is missing";
      return false;
    }
    materials.push_back(m);
    pending.clear();
    return true;
  };

  bool continued = false;
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<std::string> words = split_words(line);
    bool continues = !words.empty() && words.back() == "&";
    if (continues) words.pop_back();
    if (!continued) {
      if (!flush()) return false;
      first_line = lineno;
    }
    pending.insert(pending.end(), words.begin(), words.end());
    continued = continues;
  }
  if (continued) {
    message = filename + ":" + std::to_string(lineno) + ": file ends after a continuation '&'";
    return false;
  }
  if (!flush()) return false;
  if (materials.empty()) {
    message = filename + ": no materials defined";
    return false;
  }
  return true;
}

}    // namespace PeriVisco
}    // namespace LAMMPS_NS
