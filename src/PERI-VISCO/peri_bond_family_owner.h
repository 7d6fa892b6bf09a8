/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   What the bond family (fix PERI_NEIGH/VISCO) asks of the pair style that owns its bonds: the
   rules by which bonds are made, the history each bond and particle carries, the stable time
   step, and the running totals that restart files keep. The family includes this header only,
   not the pair style's, so that the two meet here and a new pair style that keeps a bond
   family implements these few functions.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_BOND_FAMILY_OWNER_H
#define LMP_PERI_BOND_FAMILY_OWNER_H

namespace LAMMPS_NS {
namespace PeriVisco {

  class BondFamilyOwner {
   public:

    // the horizon of bonds between particles of types itype and jtype, 0: no bonds between them
    virtual double bond_horizon(int itype, int jtype) const = 0;
    // the horizon of type itype's material (0: none given)
    virtual double type_horizon(int itype) const = 0;
    // whether type itype's material is viscoelastic (its bonds carry history)
    virtual bool type_viscoelastic(int itype) const = 0;
    // half the lattice spacing, over which the partial-volume factor ramps
    virtual double lattice_half_spacing() const = 0;
    // the history the materials need: doubles per bond and per particle, and where a
    // particle's split history begins in its own (see PairPeriLPSVisco::history_layout)
    virtual void history_layout(int &per_bond, int &per_atom, int &split_offset) const = 0;
    // the owner's working copy of the bonds' history back into the family's, before the
    // family's is read (atoms exchanged, sorted, written)
    virtual void store_bond_history() = 0;
    // the surface correction (PeriVisco::SurfaceCorrection, peri_surface_correction.h): with
    // one, the family keeps each bond's dilatation factors from its reference family
    virtual int surface_correction() const = 0;
    // pair_style ... cuts planes: the particles' spacing, over which the family moves the
    // processors' cuts between planes of particles at each reneighbouring
    // (PeriVisco::place_cuts_between_planes); 0: LAMMPS's cuts as they are
    virtual double plane_cut_spacing() const = 0;
    // the smallest stable time step of the bonds at the last report, 0 before the first
    virtual double stable_timestep_bound() const = 0;
    // the running totals of this process that a restart file keeps (RESTART_TOTALS doubles:
    // bonds broken in tension, in compression, lost, energy dissipated), read and set
    enum { RESTART_TOTALS = 4 };
    virtual void restart_totals(double *totals) const = 0;
    virtual void set_restart_totals(const double *totals) = 0;

   protected:
    // not deleted through this interface (the pair style is LAMMPS's to delete)
    ~BondFamilyOwner() = default;
  };

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
