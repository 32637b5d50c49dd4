/* A C11 trainer's view of librmrl_gts: a short curriculum on both ways of
 * making an engine, then every bad-input case, each checked to change nothing.
 * Prints "N passed, M failed" and exits non-zero on any failure. */
#include "rmrl_gts.h"

#include <math.h>
#include <stdalign.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int passed, failed;

#define CHECK(cond)                                                        \
    do {                                                                   \
        if (cond) {                                                        \
            passed++;                                                      \
        } else {                                                           \
            failed++;                                                      \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                  \
    } while (0)

#define EXPECT_STATUS(call, want)                                          \
    do {                                                                   \
        int32_t got_ = (call);                                             \
        if (got_ == (want)) {                                              \
            passed++;                                                      \
        } else {                                                           \
            failed++;                                                      \
            fprintf(stderr, "%s:%d: %s returned %d (%s), wanted %d\n", __FILE__, __LINE__, #call, \
                    got_, rmrl_gts_status_str(got_), (want));              \
        }                                                                  \
    } while (0)

static unsigned char snap_a[RMRL_GTS_MAX_SNAPSHOT_LEN], snap_b[RMRL_GTS_MAX_SNAPSHOT_LEN];

static size_t save(const RmrlGtsEngine *e, unsigned char *buf) {
    size_t len = 0;
    EXPECT_STATUS(rmrl_gts_save(e, buf, RMRL_GTS_MAX_SNAPSHOT_LEN, &len), RMRL_GTS_OK);
    return len;
}

/* Checks that a refused call left the engine's bytes as they were. */
static void expect_unchanged(const RmrlGtsEngine *e, size_t len_before) {
    size_t len = save(e, snap_b);
    CHECK(len == len_before && memcmp(snap_a, snap_b, len) == 0);
}

static double score_of(const double *task, size_t dim) {
    double d = fabs(task[0]);
    if (dim == 2 && fabs(task[1]) > d) d = fabs(task[1]);
    return -10.0 * d - 1.0;
}

/* Runs `epochs` epochs; checks every task lies inside [lo, hi]. */
static void run(RmrlGtsEngine *e, uint32_t first, uint32_t epochs, double lo, double hi) {
    size_t dim = 0, nx = 0, ny = 0;
    EXPECT_STATUS(rmrl_gts_shape(e, &dim, &nx, &ny), RMRL_GTS_OK);
    double tasks[2 * RMRL_GTS_MAX_TASKS], scores[RMRL_GTS_MAX_TASKS];
    for (uint32_t epoch = first; epoch < first + epochs; epoch++) {
        size_t n = 0;
        EXPECT_STATUS(rmrl_gts_next_tasks(e, epoch, tasks, RMRL_GTS_MAX_TASKS, &n), RMRL_GTS_OK);
        int inside = 1;
        for (size_t i = 0; i < n; i++) {
            for (size_t k = 0; k < dim; k++) inside &= tasks[i * dim + k] >= lo && tasks[i * dim + k] <= hi;
            scores[i] = score_of(&tasks[i * dim], dim);
        }
        CHECK(inside);
        EXPECT_STATUS(rmrl_gts_record(e, epoch, tasks, scores, n), RMRL_GTS_OK);
    }
}

/* The allocation-free path: the engine lives in this static buffer. */
static alignas(64) unsigned char engine_memory[1 << 20];

static void caller_memory_curriculum(void) {
    RmrlGtsConfig config;
    EXPECT_STATUS(rmrl_gts_config_default(&config), RMRL_GTS_OK);
    CHECK(config.tasks_per_epoch == 40 && config.tau_max == 3.0 && config.strategy == RMRL_GTS_STRATEGY_RMRL_GTS);
    CHECK(rmrl_gts_engine_size() <= sizeof engine_memory && rmrl_gts_engine_align() <= 64);
    RmrlGtsEngine *e = NULL;
    EXPECT_STATUS(rmrl_gts_init(engine_memory, sizeof engine_memory, &config, &e), RMRL_GTS_OK);
    CHECK((void *)e == (void *)engine_memory);
    run(e, 0, 120, 0.0, 3.0);
    RmrlGtsRegions r;
    EXPECT_STATUS(rmrl_gts_regions(e, &r), RMRL_GTS_OK);
    CHECK(r.expansions == 2 && r.m1 < r.m2 && r.tau_mean >= 0.0 && r.tau_mean <= 3.0);
    double p[64];
    size_t bins = 0;
    EXPECT_STATUS(rmrl_gts_p(e, RMRL_GTS_REGION_MIDDLE, p, 64, &bins), RMRL_GTS_OK);
    double sum = 0.0;
    for (size_t b = 0; b < bins; b++) sum += p[b];
    CHECK(bins == 30 && fabs(sum - 1.0) < 1e-12);
}

static void heap_curriculum_with_restore(void) {
    RmrlGtsConfig config;
    rmrl_gts_config_default(&config);
    config.space_kind = RMRL_GTS_SPACE_SYMMETRIC_2D;
    config.tau_min = -2.0;
    config.tau_max = 2.0;
    config.tasks_per_epoch = 20;
    config.seed = 42;
    RmrlGtsEngine *a = NULL, *b = NULL;
    EXPECT_STATUS(rmrl_gts_new(&config, &a), RMRL_GTS_OK);
    EXPECT_STATUS(rmrl_gts_new(&config, &b), RMRL_GTS_OK);
    run(a, 0, 7, -2.0, 2.0);
    size_t len = save(a, snap_a);
    EXPECT_STATUS(rmrl_gts_restore(b, snap_a, len), RMRL_GTS_OK);
    double ta[40], tb[40];
    size_t na = 0, nb = 0;
    EXPECT_STATUS(rmrl_gts_next_tasks(a, 7, ta, 20, &na), RMRL_GTS_OK);
    EXPECT_STATUS(rmrl_gts_next_tasks(b, 7, tb, 20, &nb), RMRL_GTS_OK);
    CHECK(na == 20 && nb == 20 && memcmp(ta, tb, sizeof ta) == 0);
    rmrl_gts_free(a);
    rmrl_gts_free(b);
    rmrl_gts_free(NULL);
}

static void bad_input_changes_nothing(void) {
    RmrlGtsConfig config, bad;
    rmrl_gts_config_default(&config);
    RmrlGtsEngine *e = NULL;
    EXPECT_STATUS(rmrl_gts_new(&config, &e), RMRL_GTS_OK);

    bad = config; bad.tau_min = 4.0;
    RmrlGtsEngine *none = NULL;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_BOX);
    CHECK(none == NULL);
    bad = config; bad.bin_width = 0.0;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_BIN_WIDTH);
    bad = config; bad.bin_width = 0.001;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_TOO_MANY_BINS);
    bad = config; bad.delta = -0.5;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_DELTA);
    bad = config; bad.tasks_per_epoch = 0;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_TASK_COUNT);
    bad = config; bad.tasks_per_epoch = RMRL_GTS_MAX_TASKS + 1;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_TASK_COUNT_OVER_CAPACITY);
    bad = config; bad.n_epoch = 0;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_EPOCH_COUNT);
    bad = config; bad.n_interval = 0;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_INTERVAL_COUNT);
    bad = config; bad.space_kind = 17;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_SPACE_KIND);
    bad = config; bad.strategy = -1;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_STRATEGY);
    bad = config; bad.weight_mode = 5;
    EXPECT_STATUS(rmrl_gts_new(&bad, &none), RMRL_GTS_ERR_INVALID_WEIGHT_MODE);
    EXPECT_STATUS(rmrl_gts_new(NULL, &none), RMRL_GTS_ERR_NULL_POINTER);

    double tasks[2 * RMRL_GTS_MAX_TASKS] = {0}, scores[RMRL_GTS_MAX_TASKS + 1] = {0};
    size_t n = 0, len = save(e, snap_a);
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, 1), RMRL_GTS_ERR_OUT_OF_ORDER);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_next_tasks(e, 3, tasks, 40, &n), RMRL_GTS_ERR_WRONG_EPOCH);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_next_tasks(e, 0, tasks, 39, &n), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_next_tasks(e, 0, NULL, 40, &n), RMRL_GTS_ERR_NULL_POINTER);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_regions(e, &(RmrlGtsRegions){0}), RMRL_GTS_ERR_NO_REGIONS);

    EXPECT_STATUS(rmrl_gts_next_tasks(e, 0, tasks, 40, &n), RMRL_GTS_OK);
    for (size_t i = 0; i < n; i++) scores[i] = -tasks[i];
    len = save(e, snap_a);
    EXPECT_STATUS(rmrl_gts_record(e, 1, tasks, scores, n), RMRL_GTS_ERR_WRONG_EPOCH);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, 0), RMRL_GTS_ERR_EMPTY_RECORD);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, RMRL_GTS_MAX_TASKS + 1), RMRL_GTS_ERR_LENGTH_OVER_CAPACITY);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_record(e, 0, NULL, scores, n), RMRL_GTS_ERR_NULL_POINTER);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_record(e, 0, (const double *)((const char *)tasks + 1), scores, n), RMRL_GTS_ERR_MISALIGNED);
    expect_unchanged(e, len);
    scores[5] = NAN;
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, n), RMRL_GTS_ERR_NON_FINITE_SCORE);
    expect_unchanged(e, len);
    scores[5] = INFINITY;
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, n), RMRL_GTS_ERR_NON_FINITE_SCORE);
    expect_unchanged(e, len);
    scores[5] = -1.0;
    double saved = tasks[9];
    tasks[9] = 3.5;
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, n), RMRL_GTS_ERR_TASK_OUTSIDE_BOX);
    expect_unchanged(e, len);
    tasks[9] = saved;
    double p[64];
    size_t bins = 0;
    EXPECT_STATUS(rmrl_gts_p(e, 42, p, 64, &bins), RMRL_GTS_ERR_INVALID_REGION);
    EXPECT_STATUS(rmrl_gts_f(e, p, 10, &bins), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
    unsigned char small[16];
    EXPECT_STATUS(rmrl_gts_save(e, small, sizeof small, &bins), RMRL_GTS_ERR_BUFFER_TOO_SMALL);
    memcpy(snap_b, snap_a, len);
    snap_b[len / 2] ^= 1;
    EXPECT_STATUS(rmrl_gts_restore(e, snap_b, len), RMRL_GTS_ERR_BAD_SNAPSHOT);
    expect_unchanged(e, len);
    EXPECT_STATUS(rmrl_gts_record(e, 0, tasks, scores, n), RMRL_GTS_OK);
    rmrl_gts_free(e);

    CHECK(strcmp(rmrl_gts_status_str(RMRL_GTS_ERR_NON_FINITE_SCORE), "a score is NaN or infinite") == 0);
    CHECK(strcmp(rmrl_gts_status_str(12345), "unknown status code") == 0);
    CHECK(strlen(rmrl_gts_version()) > 0);
    /* The header this program was compiled with is the library's. */
    CHECK(strcmp(rmrl_gts_version(), RMRL_GTS_VERSION_STRING) == 0);
}

/* A 3D box off its easy point (SPEC §9), as C declares it: three coordinates a
 * task, its bins per axis, a refused box with its status, and a version-3 snapshot. */
static void box_curriculum(void) {
    RmrlGtsBoxConfig c;
    EXPECT_STATUS(rmrl_gts_box_config_default(&c), RMRL_GTS_OK);
    const double low[3] = {-1.0, 0.0, 0.0}, high[3] = {2.0, 1.0, 4.0}, easy[3] = {0.0, 0.5, 1.0};
    const double scale[3] = {1.0, 0.5, 2.0}, width[3] = {0.5, 0.25, 1.0};
    c.dim = 3;
    memcpy(c.low, low, sizeof low);
    memcpy(c.high, high, sizeof high);
    memcpy(c.easy, easy, sizeof easy);
    memcpy(c.scale, scale, sizeof scale);
    memcpy(c.bin_width, width, sizeof width);
    c.tasks_per_epoch = 24;
    c.interpolation = RMRL_GTS_INTERPOLATION_PCHIP;
    RmrlGtsBoxConfig bad = c;
    bad.easy[2] = 5.0;
    RmrlGtsEngine *e = NULL;
    EXPECT_STATUS(rmrl_gts_box_new(&bad, &e), RMRL_GTS_ERR_INVALID_EASY_POINT);
    CHECK(e == NULL);
    EXPECT_STATUS(rmrl_gts_box_new(&c, &e), RMRL_GTS_OK);
    size_t dim = 0, bins[RMRL_GTS_MAX_DIM] = {0};
    EXPECT_STATUS(rmrl_gts_bins_per_axis(e, &dim, bins), RMRL_GTS_OK);
    CHECK(dim == 3 && bins[0] == 6 && bins[1] == 4 && bins[2] == 4);
    double tasks[3 * 24], scores[24];
    size_t n = 0;
    for (uint32_t epoch = 0; epoch < 10; epoch++) {
        EXPECT_STATUS(rmrl_gts_next_tasks(e, epoch, tasks, 24, &n), RMRL_GTS_OK);
        for (size_t i = 0; i < n; i++) {
            for (size_t k = 0; k < 3; k++) CHECK(low[k] <= tasks[3 * i + k] && tasks[3 * i + k] <= high[k]);
            scores[i] = -fabs(tasks[3 * i]) - fabs(tasks[3 * i + 2] - 1.0);
        }
        EXPECT_STATUS(rmrl_gts_record(e, epoch, tasks, scores, n), RMRL_GTS_OK);
    }
    RmrlGtsBoxConfig back;
    EXPECT_STATUS(rmrl_gts_get_box_config(e, &back), RMRL_GTS_OK);
    CHECK(back.dim == 3 && back.interpolation == RMRL_GTS_INTERPOLATION_PCHIP && back.scale[1] == 0.5);
    static unsigned char snapshot[RMRL_GTS_MAX_BOX_SNAPSHOT_LEN];
    size_t len = 0;
    EXPECT_STATUS(rmrl_gts_save(e, snapshot, sizeof snapshot, &len), RMRL_GTS_OK);
    CHECK(len > 12 && snapshot[8] == 3); /* format version 3, little-endian */
    rmrl_gts_free(e);
}

int main(void) {
    caller_memory_curriculum();
    heap_curriculum_with_restore();
    bad_input_changes_nothing();
    box_curriculum();
    printf("librmrl_gts %s\n", rmrl_gts_version());
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
