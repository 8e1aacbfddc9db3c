/* vw_threads.h - the thread limit of OpenVDB's and NanoVDB's own parallel loops (reading,
 * converting to NanoVDB, level-set finishing, writing), which run on TBB's pool rather than
 * on voxwarp's workers (src/core/parallel.h). The command sets it from --threads so that a
 * farm slot of N cores gets N busy threads; the library leaves TBB to its host. */
#ifndef VW_THREADS_H
#define VW_THREADS_H

#ifdef __cplusplus
extern "C" {
#endif

/* At most n TBB threads from now on, process-wide (n >= 1); a later call replaces it. */
void vw_volume_limit_threads(int n);

#ifdef __cplusplus
}
#endif

#endif
