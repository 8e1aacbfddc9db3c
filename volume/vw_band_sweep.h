/* vw_band_sweep.h - a level set's narrow band recomputed in place from frozen values near
 * its surface, by fast sweeping (Zhao 2005) over the band only: the memory is the band's
 * own plus a bit mask, where OpenVDB's dilateSdf copies the grid several times over. */
#ifndef VW_BAND_SWEEP_H
#define VW_BAND_SWEEP_H

#include <openvdb/openvdb.h>

namespace vw {

/* grid: a level set whose active voxels are the frozen seeds (signed distances, index
 * voxels within about one voxel of the zero crossing) and whose inactive values carry the
 * sign (inside < 0). Grows the active band by `layers` voxels (face and edge neighbours),
 * solves |grad phi| = 1 on the new voxels with the seeds fixed (Godunov upwind update,
 * Gauss-Seidel in the 8 sweep orders, leaves updated in parallel in 8 colours so that no
 * two leaves updated at once touch), and leaves every voxel it reaches active. */
/* kept: only the voxels whose distance ends below it (world units) need converge; the
 * others end at upper bounds of theirs, which the caller trims (infinity: every voxel
 * converges). */
void sweep_band_in_place(openvdb::FloatGrid &grid, int layers, float kept);

} // namespace vw

#endif
