/* far_field_study: how well a Barnes-Hut aggregation of far features would do for the
 * feature warp's default weights w = (a + d)^-b, a = 1 voxel, b = 2 (docs/math.md, "Many
 * features"). Point features at random in a 256^3 box, each moved by a random translation
 * of up to 3 voxels per axis; at 200 random points y it compares the aggregated D(y) with
 * the exact Eq. 3 sum and prints, per opening angle theta (a node of radius r at distance
 * d is aggregated when r / (a + d) < theta, as one term at its centre with the sum of its
 * translations): terms visited per evaluation, the measured largest error, and the largest
 * error bound that can be proven from what a node stores (its weight may be off by
 * (1 - eps)^-b - 1, its displacement by at most twice the largest move).
 *
 *     cc -O2 tests/bench/far_field_study.c -o /tmp/far_field_study -lm
 *     /tmp/far_field_study 10000
 *
 * A study, not part of the engine or the test suite. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_FEATURES = 20000, MAX_NODES = 3 * MAX_FEATURES, LEAF_SIZE = 4, SAMPLES = 200 };
static const double A = 1.0, B = 2.0, BOX = 256.0, MOVE = 3.0;

typedef struct node {
    double c[3], r, count, moves[3]; /* centre, radius, features, sum of their moves */
    int lo, hi, kid[2];
} node;

static double pos[MAX_FEATURES][3], move[MAX_FEATURES][3];
static int order[MAX_FEATURES];
static node nodes[MAX_NODES];
static int node_count;

static double uniform(void) {
    return rand() / (double)RAND_MAX;
}

static double weight(double d) {
    return pow(A + d, -B);
}

static double dist(const double a[3], const double b[3]) {
    double s = 0;
    for (int k = 0; k < 3; ++k)
        s += (a[k] - b[k]) * (a[k] - b[k]);
    return sqrt(s);
}

static int axis_of;
static int by_axis(const void *a, const void *b) {
    double d = pos[*(const int *)a][axis_of] - pos[*(const int *)b][axis_of];
    return (d > 0) - (d < 0);
}

static int build(int lo, int hi) {
    int id = node_count++;
    node *n = &nodes[id];
    double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    memset(n, 0, sizeof *n);
    n->lo = lo, n->hi = hi, n->kid[0] = n->kid[1] = -1, n->count = hi - lo;
    for (int i = lo; i < hi; ++i)
        for (int k = 0; k < 3; ++k) {
            mn[k] = fmin(mn[k], pos[order[i]][k]), mx[k] = fmax(mx[k], pos[order[i]][k]);
            n->moves[k] += move[order[i]][k];
        }
    for (int k = 0; k < 3; ++k)
        n->c[k] = 0.5 * (mn[k] + mx[k]);
    for (int i = lo; i < hi; ++i)
        n->r = fmax(n->r, dist(pos[order[i]], n->c));
    if (hi - lo <= LEAF_SIZE) return id;
    axis_of = 0;
    for (int k = 1; k < 3; ++k)
        if (mx[k] - mn[k] > mx[axis_of] - mn[axis_of]) axis_of = k;
    qsort(order + lo, (size_t)(hi - lo), sizeof *order, by_axis);
    int a = build(lo, (lo + hi) / 2), b = build((lo + hi) / 2, hi);
    nodes[id].kid[0] = a, nodes[id].kid[1] = b;
    return id;
}

typedef struct sum {
    double num[3], den, bound;
    long visits;
} sum;

static void walk(int id, const double y[3], double theta, sum *s) {
    const node *n = &nodes[id];
    double d = dist(y, n->c), eps = n->r / (A + d);
    if (n->kid[0] >= 0 && eps >= theta) {
        walk(n->kid[0], y, theta, s);
        walk(n->kid[1], y, theta, s);
        return;
    }
    if (n->kid[0] < 0) { /* a leaf of the tree: its features exactly */
        for (int i = n->lo; i < n->hi; ++i) {
            double w = weight(dist(y, pos[order[i]]));
            s->den += w;
            for (int k = 0; k < 3; ++k)
                s->num[k] += w * move[order[i]][k];
            s->visits++;
        }
        return;
    }
    double w = weight(d);
    s->den += n->count * w;
    for (int k = 0; k < 3; ++k)
        s->num[k] += w * n->moves[k];
    s->visits++;
    s->bound += (pow(1 - eps, -B) - 1) * n->count * w * 2 * MOVE * sqrt(3.0);
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 10000;
    if (n < 1 || n > MAX_FEATURES) return fprintf(stderr, "1 .. %d features\n", MAX_FEATURES), 2;
    srand(7);
    for (int i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k)
            pos[i][k] = uniform() * BOX, move[i][k] = (2 * uniform() - 1) * MOVE;
        order[i] = i;
    }
    int root = build(0, n);
    const double thetas[] = {0.5, 0.3, 0.2, 0.1, 0.05};
    for (size_t t = 0; t < sizeof thetas / sizeof *thetas; ++t) {
        double worst = 0, worst_bound = 0;
        long visits = 0;
        for (int q = 0; q < SAMPLES; ++q) {
            double y[3] = {uniform() * BOX, uniform() * BOX, uniform() * BOX}, num[3] = {0},
                   den = 0, e = 0;
            for (int i = 0; i < n; ++i) { /* Eq. 3 exactly */
                double w = weight(dist(y, pos[i]));
                den += w;
                for (int k = 0; k < 3; ++k)
                    num[k] += w * move[i][k];
            }
            sum s = {{0}, 0, 0, 0};
            walk(root, y, thetas[t], &s);
            for (int k = 0; k < 3; ++k)
                e += pow(s.num[k] / s.den - num[k] / den, 2);
            worst = fmax(worst, sqrt(e));
            worst_bound = fmax(worst_bound, s.bound / s.den);
            visits += s.visits;
        }
        printf("%d features, theta %.2f: %.0f terms visited per evaluation (exact: %d), "
               "measured max error %.4f voxels, provable bound %.3f voxels\n",
               n, thetas[t], (double)visits / SAMPLES, n, worst, worst_bound);
    }
    return 0;
}
