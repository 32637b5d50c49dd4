/* The README's C example, compiled and run by tests/run-abi.sh so that it stays true. */
#include <stdio.h>
#include <rmrl_gts.h>
static double train_and_score(double v) { return -10.0 * v; } /* stands in for a MAML step */
int main(void) {
    RmrlGtsConfig cfg; rmrl_gts_config_default(&cfg);             /* v in [0, 3], RMRL-GTS, N = 40 */
    RmrlGtsEngine *e = NULL;
    if (rmrl_gts_new(&cfg, &e) != RMRL_GTS_OK) return 1;
    double tasks[RMRL_GTS_MAX_TASKS], scores[RMRL_GTS_MAX_TASKS];
    for (uint32_t epoch = 0; epoch < cfg.n_epoch; epoch++) {
        size_t n = 0;
        rmrl_gts_next_tasks(e, epoch, tasks, RMRL_GTS_MAX_TASKS, &n);  /* which tasks now? */
        for (size_t i = 0; i < n; i++) scores[i] = train_and_score(tasks[i]);
        int32_t s = rmrl_gts_record(e, epoch, tasks, scores, n);      /* how did they go? */
        if (s != RMRL_GTS_OK) { fprintf(stderr, "%s\n", rmrl_gts_status_str(s)); return 1; }
    }
    rmrl_gts_free(e);
    return 0;
}
