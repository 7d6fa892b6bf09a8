/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The elastic bonds of the pair list in lattice order (pair_style ... kernel lattice): the
   particles of one process, local and ghost, as the sites of one simple cubic lattice (their
   reference positions), numbered lexicographically in the box of sites they take (x fastest, or
   the axis along which the rows fill more blocks of eight: choose_axis_order);
   each bond as one bit, at the site with the smaller number and the stencil offset to the other
   end. The dilatation and force passes take eight consecutive sites at a time and one offset
   after another: the eight partners are eight consecutive sites, read and written with plain
   vector loads and stores, where the pair list gathers each partner by its index.

   Why: the pair list's passes are bound by the instructions of those gathers and scatters (a
   dozen cycles per bond and pass on this project's machine; doc/performance-experiments.md),
   and the processors' own gather and scatter instructions are slower still.
   bench/lattice_order.cpp measures the two layouts side by side.

   The bonds with the split viscoelastic history (PairPeriLPSVisco: one deviatoric Prony term)
   may come too, as bits of their own in the blocks that hold any: per bond its back extension
   eb and its extension less fold eb, in lattice order beside the bit, which the dilatation pass
   advances as the pair list's lengths_and_terms_history does (the same arithmetic per bond).
   Where every such bond has the same G_1 / G at both ends, eb folds into the extension and the
   force state is an elastic bond's; else (fold 0) it takes eb.

   What it keeps: per site its particle's position, the force-state coefficients A and b of
   PeriVisco::bond_force_state, its volume and failure screen, and the sums it forms (theta's,
   the forces); per bond nothing but the bit. r, e and 1 / r are formed again in the force pass,
   and a bond's reference length and influence are its offset's (the lattice's r0 differs from
   the family's, which the reference positions' round-off made, by about 1e-16 of r0). The sums
   are taken in lattice order: not the pair list's bits (the tests compare the two to round-off).
------------------------------------------------------------------------- */

#ifndef LMP_PERI_LATTICE_BONDS_H
#define LMP_PERI_LATTICE_BONDS_H

#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  struct RelaxationStep;

  class LatticeBonds {
   public:
    // a bond whose failure or contact test is due this step (the force pass's screen)
    struct Flagged {
      int site, offset;
    };

    // whether coordinate x is a site's of the lattice of spacing lc through lo: the lattice
    // command's positions are (c + origin) lc to round-off (pair_style's check at init, and
    // place_sites)
    static bool on_lattice(double x, double lo, double lc, std::int64_t &cells)
    {
      const double c = (x - lo) / lc;
      cells = std::llround(c);
      return std::fabs(c - (double) cells) <= 1.0e-6;
    }
    // the sites of particles 0 .. nall - 1 from their reference positions x0 on the lattice of
    // spacing lc; an empty string, or why they are not the sites of one lattice
    std::string place_sites(int nall, double **x0, double lc);
    // the stencil: every lattice vector within 'reach' spacings (the horizon's), the bits of
    // none; an empty string, or why there is none
    std::string begin_bonds(double reach);
    // the bonds of particle i with particles partner[0 .. n - 1]: each one's bit set, its
    // offset into offset[m], or -1 where it is not a stencil offset (its bit not set); with
    // 'place' as bonds with the split history (their eb and e - fold eb 0 until set_history),
    // each one's place among the history bonds' values into place[m], -1 where it has none
    void add_bonds(int i, const int *partner, int n, int *offset, long *place = nullptr);
    // after the bonds, per site: volume, and the smallest failure thresholds of its type (the
    // screen of PeriVisco::TensionCompressionFailure, e > s_t r0 or e < -s_c r0), and the
    // fold G_1 / G of the history bonds (null: none); 'back': their history is not folded
    // (fold 0), their force state takes eb (PeriVisco::bond_force_state with eb)
    void finish_bonds(int nlocal, const double *volume, const double *screen_tension,
                      const double *screen_compression, const double *fold = nullptr,
                      bool back = false);

    int offsets() const { return (int) offset_site.size(); }
    // the axis (0 x, 1 y, 2 z) that the site numbering takes d-th fastest (choose_axis_order)
    int numbering_axis(int d) const { return axis_order[d]; }
    // the offset's lattice vector (in spacings)
    void offset_vector(int k, int &di, int &dj, int &dk) const
    {
      di = offset_di[k];
      dj = offset_dj[k];
      dk = offset_dk[k];
    }
    // the offsets' reference lengths and influence times partial-volume factor (omega beta), set
    // by the pair style after begin_bonds
    std::vector<double> length0, omega_beta;

    // the same local particles, other ghosts: renumbering[g - nlocal] the new index of ghost g
    // (-1: gone), n the particles now (PairPeriLPSVisco::renumber_ghost_partners)
    void renumber_ghosts(int nlocal, const std::vector<int> &renumbering, int n);
    // a bond of the pair list that breaks leaves the lattice's bonds (nothing if it is not one)
    void clear_bond(int i, int j) { (void) set_bond(i, j, false); }
    int atom_at(int site) const { return site_atom[site]; }
    // some site holds a bond (when placed: a bond broken since leaves its block counted)
    bool has_bonds() const { return bonded_blocks > 0; }
    // some site holds a bond with history (when placed)
    bool has_history_bonds() const { return !history_block_list.empty(); }
    // at a history bond's place (add_bonds) its back extension eb and its extension less fold
    // eb, e - fold eb, of the last dilatation pass (the pair list's copy,
    // PairPeriLPSVisco::lattice_history_to_list). A place holds until the bonds are begun again
    void get_history(long place, double &back, double &folded) const
    {
      back = back_extension[place];
      folded = folded_extension[place];
    }
    void set_history(long place, double back, double folded)
    {
      back_extension[place] = back;
      folded_extension[place] = folded;
    }
    // the offset's other end of a site
    int partner_site(int site, int k) const { return site + offset_site[k]; }

    // the dilatation pass: theta_i += sum w r0 e over the lattice's bonds of the local
    // particles 0 .. nlocal - 1 (both ends' terms; theta null: kept for add_energy_sums),
    // positions x of all; with energy_sums also each site's sum w e^2
    // With 'history' the history bonds too, whose eb advance by 'step'
    // (RelaxationStep::advance(e_old, e, eb), e_old = the kept e - fold eb plus fold eb) and
    // whose E = e - fold eb is kept for the force pass; with energy_sums, folded, their sums of
    // w (E^2 + f (1 - f) eb^2) (with the elastic bonds' w e^2) and of w r0 eb, or not folded,
    // w e^2, w d^2 and w r0 d (add_energy_sums)
    void dilatation(int nlocal, double **x, double *theta, bool energy_sums,
                    bool history = false, const RelaxationStep *step = nullptr);
    // the last dilatation pass's sums of the local particles added to rows of 'stride' values
    // (PeriVisco::DeviatoricEnergySum): sum w r0 e at 'r0_e', sum w e^2 at 'e_e', and where it
    // took history bonds whose force state takes eb, their sums w d^2 at 'd_d' and w r0 d at
    // 'r0_d', d = e - eb
    void add_energy_sums(int nlocal, double *rows, int stride, int r0_e, int e_e, int d_d = -1,
                         int r0_d = -1) const;
    // the force pass (the positions of the dilatation pass of the same step) with the
    // coefficients of PeriVisco::bond_force_state (end_coef: stride 'stride', SUM_TERM and
    // SHEAR_TERM at 'sum' and 'shear', local and ghost particles) added to f of the local
    // particles; the bonds near a threshold or in contact (r < contact_max and r < 0.9 r0) are
    // appended to 'flagged' for their tests. With 'tally' (7 values): the sum of w e t over the
    // local ends' halves (PeriVisco::bond_energy_from_force, from the dilatation pass's sums:
    // A_i sum w r0 e + b_i sum w e^2; where it took them) added to tally[0], the virial of the
    // bonds (half of a bond with a ghost end, ev_tally's share) to tally[1 .. 6]
    // With 'history' the history bonds too, their force states those of elastic bonds of the
    // kept extension E = e - fold eb, or (finish_bonds's 'back') with eb, less (g_p + g_q) eb
    // (the screen from e itself); with tally and the dilatation pass's sums the folded bonds'
    // energy (PeriVisco::folded_bond_energy_from_force), and the virial of all
    struct EndCoefficients {
      // per particle (local and ghost) 'stride' values: A at 'sum', b at 'shear', and for the
      // history bonds g at 'back', C at 'back_energy'
      const double *coef;
      int stride, sum, shear, back, back_energy;
    };
    void forces(int nlocal, const EndCoefficients &coefficients, double contact_max, double **f,
                std::vector<Flagged> &flagged, double *tally = nullptr, bool history = false);

    // the AVX-512 loops where the processor has them (and lanes_only is false)
    bool vector_kernels() const;
    // the tests' switch to the lane-by-lane loops (which give the same bits) on any processor
    static bool lanes_only;
    double memory_usage() const;

    // the passes' view of the arrays (peri_lattice_bonds.cpp)
    struct Arrays;

   private:
    void choose_axis_order(int n, const std::int64_t *extent, int *axis) const;

    int nall = 0, nsites = 0, blocks = 0, site_pad = 0;
    int box_nx = 0, box_ny = 0, box_nz = 0;    // along axis_order[0], [1], [2]
    int axis_order[3] = {0, 1, 2};
    int stencil = 0;    // offsets within +-stencil sites in each direction
    std::vector<int> atom_site, site_atom;
    std::vector<int> offset_site, offset_di, offset_dj, offset_dk;
    std::vector<int> offset_index;    // by lattice vector, -1 for none
    // the atoms' lattice coordinates at 3 a .. 3 a + 2 (in spacings from the box's corner: less
    // than 2^30), in the numbering's order of the axes (fastest first: choose_axis_order)
    std::vector<int> site_coordinates;
    // per block of eight sites and offset: the lanes with a bond
    std::vector<unsigned char> intact;
    std::vector<unsigned char> block_bonded;
    // per site
    std::vector<double> xs, ys, zs, sum_term, shear_term, volume, screen_t, screen_c;
    std::vector<double> local;    // 1 for a local particle's site, 0 for a ghost's or none
    std::vector<double> theta_site, weight_e_e, fx, fy, fz;
    bool energy_summed = false;    // the last dilatation pass summed w e^2
    int bonded_blocks = 0;
    // the history bonds: per block its index among the blocks that hold any (-1: none), the
    // block of each of those, and per such block and offset its lanes' bits, then their eb and
    // e - fold eb (8 lanes per block and offset); per site the fold G_1 / G
    std::vector<int> history_block, history_block_list;
    std::vector<unsigned char> history_intact;
    std::vector<double> back_extension, folded_extension, fold_site;
    // per site, the history bonds' energy: f (1 - f), C (BACK_ENERGY_TERM) and the dilatation
    // pass's sum w r0 eb
    std::vector<double> fold_product, back_energy_term, back_r0;
    bool history_summed = false;    // the last dilatation pass summed the history bonds' energy
    // the history is not folded: per site g (BACK_TERM) of the force state, and the dilatation
    // pass's sum w d^2 (its sum w r0 d in back_r0)
    bool history_back = false;
    std::vector<double> back_term, weight_d_d;

    int set_bond(int i, int j, bool bonded);
    int vector_of(int i, int j, int &p) const;
    // the offset of lattice vector (vx, vy, vz) (in spacings), -1 for none of the stencil's
    int offset_of(int vx, int vy, int vz) const
    {
      if (std::abs(vx) > stencil || std::abs(vy) > stencil || std::abs(vz) > stencil) return -1;
      const int side = 2 * stencil + 1;
      return offset_index[((size_t) (vz + stencil) * side + (vy + stencil)) * side +
                          (vx + stencil)];
    }
    void gather_positions(double **x);
    Arrays arrays();
  };

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
