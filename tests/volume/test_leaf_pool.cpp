/* test_leaf_pool.cpp - vw::LeafPool (volume/vw_leaf_pool.cpp) and the output leaves made
 * from it (vw_leaf_new): a dropped tree's leaves are taken whole (the tree keeps none),
 * popped by two threads at once each exactly once, and then none; those not popped are
 * freed with the pool (LeakSanitizer checks in CI); and a warp's output leaf made from a
 * reused input leaf is the one vw_leaf_new promises: at its origin, all inactive, all
 * background, whatever the input leaf held. */
#include "expect.h"
#include "vw_internal.h"

#include <atomic>
#include <cstdio>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

using openvdb::Coord;

using vw_test::expect;

/* 400 leaves of active voxels valued 7 */
openvdb::FloatTree::Ptr make_tree() {
    auto tree = std::make_shared<openvdb::FloatTree>(0.5f);
    for (int n = 0; n < 400; ++n)
        tree->setValueOn(Coord(8 * (n % 20), 8 * (n / 20), -16), 7.0f);
    return tree;
}

void test_pops_each_once() {
    auto tree = make_tree();
    vw::LeafPool pool;
    pool.take_from(*tree);
    expect(tree->leafCount() == 0, "the tree keeps no leaf");
    std::vector<vw::FloatLeaf *> got[2];
    std::thread other([&] {
        while (vw::FloatLeaf *l = pool.pop_float())
            got[1].push_back(l);
    });
    while (vw::FloatLeaf *l = pool.pop_float())
        got[0].push_back(l);
    other.join();
    std::set<vw::FloatLeaf *> all(got[0].begin(), got[0].end());
    all.insert(got[1].begin(), got[1].end());
    expect(got[0].size() + got[1].size() == 400 && all.size() == 400,
           "400 leaves popped, each once: " + std::to_string(got[0].size()) + " + " +
               std::to_string(got[1].size()) + ", " + std::to_string(all.size()) + " distinct");
    expect(pool.pop_float() == nullptr && pool.pop_vec3() == nullptr, "then none");
    for (vw::FloatLeaf *l : all)
        delete l;
}

void test_rest_freed() {
    auto tree = make_tree();
    vw::LeafPool pool;
    pool.take_from(*tree);
    delete pool.pop_float(); /* one taken, 399 left for the pool to free */
    pool.clear();
    expect(pool.pop_float() == nullptr, "cleared: none left");
}

/* the output leaf made from a reused one (through a file whose grid has a pool) */
void test_reused_output_leaf() {
    vw_file file;
    file.grids.push_back(std::make_unique<vw::InputGrid>());
    vw::InputGrid &in = *file.grids[0];
    in.grid = openvdb::FloatGrid::create(make_tree());
    in.grid->setName("density");
    in.info.kind = VW_GRID_FLOAT;
    in.info.background[0] = 0.5f;
    in.name = "density";
    in.dropped_leaves.take_from(openvdb::gridPtrCast<openvdb::FloatGrid>(in.grid)->tree());
    vw_out_grid out;
    out.owner = &file;
    out.index = 0;
    out.kind = VW_GRID_FLOAT;
    out.background[0] = 0.5f;
    out.fgrid = openvdb::FloatGrid::create(0.5f);
    const int32_t origin[3] = {800, -8, 64};
    float *values = nullptr;
    vw_leaf *leaf = vw_leaf_new(&out, origin, &values);
    expect(leaf && values && leaf->fleaf, "a leaf");
    if (leaf && leaf->fleaf) {
        expect(leaf->fleaf->origin() == Coord(800, -8, 64), "at its origin");
        expect(leaf->fleaf->isEmpty(), "all inactive");
        bool background = true;
        for (int n = 0; n < 512; ++n)
            background &= values[n] == 0.5f;
        expect(background, "all background (the input leaf held 7 and 0.5)");
    }
    vw_leaf_free(leaf);
}

} // namespace

int main() {
    vw::ensure_initialized();
    test_pops_each_once();
    test_rest_freed();
    test_reused_output_leaf();
    return vw_test::report("test_leaf_pool", "leaves popped once each, reused leaves reset");
}
