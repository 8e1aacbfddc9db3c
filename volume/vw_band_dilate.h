/* vw_band_dilate.h - a float tree's active voxels grown by their face and edge neighbours,
 * leaf by leaf in parallel: the band sweep's topology (the same voxels as OpenVDB's
 * dilateActiveValues with NN_FACE_EDGE, whose leaf loop runs on one thread here). */
#ifndef VW_BAND_DILATE_H
#define VW_BAND_DILATE_H

#include <openvdb/openvdb.h>

namespace vw {

/* Activates every voxel within `layers` steps of an active voxel, a step reaching the 18
 * face and edge neighbours. A new leaf takes the value of the tile it replaces (a level
 * set's inactive values keep their sign); new voxels keep their inactive values. Active
 * tiles are left as they are and do not grow. */
void dilate_face_edge(openvdb::FloatTree &tree, int layers);

} // namespace vw

#endif
