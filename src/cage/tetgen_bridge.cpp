// The TetGen bridge: the only C++ of the cage code. TetGen (built as a library,
// TETLIBRARY) reports failure by throwing an int (terminatetetgen); every code it throws is
// caught here and becomes one line naming the cage file.
#define TETLIBRARY
#include <tetgen.h>

#include "cage/tetgen_bridge.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

extern "C" int vw_tetgen_available(void) {
    return 1;
}

static const char *vw_tetgen_reason(int code) {
    switch (code) {
    case 1:
        return "out of memory in TetGen";
    case 2:
        return "TetGen internal error";
    case 3:
        return "self-intersecting cage (TetGen found faces that cross)";
    case 4:
        return "degenerate cage: a feature too small for TetGen's tolerance";
    case 5:
        return "degenerate cage: two faces nearly on top of each other";
    case 10:
        return "TetGen refused the input";
    default:
        return "TetGen failed";
    }
}

/* TetGen 1.5 keeps state in globals: exactinit() sets its predicates' static filter bounds
 * from each input's extent, and every tetgenmesh rewrites the class's static tables. Two
 * cages built at once (two threads reading scenes: docs/library.md, "Threads") would use
 * each other's filter bounds, so one TetGen run at a time. */
static std::mutex vw_tetgen_lock;

extern "C" int vw_tetgen_run(const vw_surface *s, const char *switches, const char *path,
                             vw_tetmesh *out, char *msg, size_t n) {
    std::lock_guard<std::mutex> one_at_a_time(vw_tetgen_lock);
    std::memset(out, 0, sizeof *out);
    try {
        tetgenio in, res;
        in.firstnumber = 0;
        in.numberofpoints = s->point_count;
        in.pointlist = new REAL[3 * (size_t)s->point_count];
        for (int i = 0; i < s->point_count; ++i)
            for (int q = 0; q < 3; ++q)
                in.pointlist[3 * i + q] = s->points[i][q];
        in.numberoffacets = s->tri_count;
        in.facetlist = new tetgenio::facet[s->tri_count];
        for (int t = 0; t < s->tri_count; ++t) {
            tetgenio::facet &f = in.facetlist[t];
            tetgenio::init(&f);
            f.numberofpolygons = 1;
            f.polygonlist = new tetgenio::polygon[1];
            tetgenio::init(&f.polygonlist[0]);
            f.polygonlist[0].numberofvertices = 3;
            f.polygonlist[0].vertexlist = new int[3];
            for (int c = 0; c < 3; ++c)
                f.polygonlist[0].vertexlist[c] = s->tris[t][c];
        }
        // TetGen 1.5.0 frees its memory twice when it throws on a self-intersection (it
        // crashes instead of reporting), so intersections are looked for first with -d,
        // which lists the intersecting faces without throwing.
        {
            tetgenio diag;
            char dsw[] = "pdQz";
            tetrahedralize(dsw, &in, &diag);
            if (diag.numberoftrifaces > 0) {
                std::snprintf(msg, n, "%s: self-intersecting cage (%d faces cross others)", path,
                              diag.numberoftrifaces);
                return 2;
            }
        }
        std::vector<char> sw(switches, switches + std::strlen(switches) + 1);
        tetrahedralize(sw.data(), &in, &res);
        if (res.numberofpoints < s->point_count || res.numberoftetrahedra <= 0 ||
            res.numberofcorners < 4) {
            std::snprintf(msg, n, "%s: TetGen made no tetrahedra (is the cage closed?)", path);
            return 2;
        }
        for (int i = 0; i < s->point_count; ++i)
            for (int q = 0; q < 3; ++q)
                if (res.pointlist[3 * i + q] != s->points[i][q]) {
                    std::snprintf(msg, n,
                                  "%s: TetGen moved cage vertex %d (merged duplicate vertices?)",
                                  path, i);
                    return 2;
                }
        out->point_count = res.numberofpoints;
        out->tet_count = res.numberoftetrahedra;
        out->rest = static_cast<double(*)[3]>(std::malloc(sizeof(double[3]) * out->point_count));
        out->tets = static_cast<int(*)[4]>(std::malloc(sizeof(int[4]) * out->tet_count));
        if (!out->rest || !out->tets) {
            vw_tetmesh_free(out);
            std::snprintf(msg, n, "%s: out of memory for the tetrahedral mesh", path);
            return 1;
        }
        for (int i = 0; i < out->point_count; ++i)
            for (int q = 0; q < 3; ++q)
                out->rest[i][q] = res.pointlist[3 * i + q];
        for (int t = 0; t < out->tet_count; ++t)
            for (int c = 0; c < 4; ++c)
                out->tets[t][c] =
                    res.tetrahedronlist[res.numberofcorners * t + c] - res.firstnumber;
        return 0;
    } catch (int code) {
        vw_tetmesh_free(out);
        std::snprintf(msg, n, "%s: %s", path, vw_tetgen_reason(code));
        return code == 1 || code == 2 ? 1 : 2;
    } catch (const std::bad_alloc &) {
        vw_tetmesh_free(out);
        std::snprintf(msg, n, "%s: out of memory in TetGen", path);
        return 1;
    }
}
