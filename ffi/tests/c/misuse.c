/*
 * misuse.c: every documented misuse of the C API returns a code and a message, never
 * crashes. Run by ffi/tests/c_api.rs:
 *   misuse SCENARIO.toml EXPORT_DIR BAD_SCENARIO.toml BAD_EXPORT_DIR TINY_BOUND_EXPORT_DIR
 * Prints one line per check; the exit status is the number of failed checks.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dss_nn.h"

static int failures = 0;

static void check(int ok, const char *what) {
    printf("%s: %s (last error: %s)\n", ok ? "ok  " : "FAIL", what, dss_nn_last_error());
    if (!ok) failures++;
}

static int error_has(const char *s) { return strstr(dss_nn_last_error(), s) != NULL; }
static int error_starts(const char *s) { return strncmp(dss_nn_last_error(), s, strlen(s)) == 0; }

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: misuse SCENARIO EXPORT BAD_SCENARIO BAD_EXPORT TINY_BOUND_EXPORT\n");
        return 100;
    }
    const char *scenario = argv[1], *export_dir = argv[2], *bad_scenario = argv[3];
    const char *bad_export = argv[4], *tiny = argv[5];

    check(strlen(dss_nn_version()) > 0, "version is a non-empty string");
    check(strcmp(dss_nn_last_error(), "") == 0, "no error before any failure");

    /* creation */
    check(!dss_nn_controller_new(NULL, "lqr") && error_has("scenario_path is NULL"), "new: NULL path");
    check(!dss_nn_controller_new(scenario, NULL) && error_has("controller_id is NULL"), "new: NULL id");
    check(!dss_nn_controller_new("/nonexistent/s.toml", "lqr") && error_has("/nonexistent/s.toml"),
          "new: missing scenario");
    check(!dss_nn_controller_new(bad_scenario, "lqr") && error_has("TOML parse error"),
          "new: malformed scenario");
    check(!dss_nn_controller_new(scenario, "pid") && error_has("unknown controller id `pid`"),
          "new: unknown controller id");
    check(!dss_nn_controller_new("\xff\xfe.toml", "lqr") && error_has("UTF-8"), "new: invalid UTF-8");
    check(!dss_nn_controller_from_export(NULL, "lqr") && error_has("export_dir is NULL"),
          "from_export: NULL dir");
    check(!dss_nn_controller_from_export("/nonexistent", "lqr") && error_has("controller.json"),
          "from_export: missing export");
    check(!dss_nn_controller_from_export(bad_export, "lqr") && error_has("controller.json"),
          "from_export: malformed controller.json");
    check(!dss_nn_controller_from_export(export_dir, "lqr-nn") && error_has("unknown controller id"),
          "from_export: unknown id");

    /* the error buffer passed back as an argument: the message is formatted from a copy */
    check(!dss_nn_controller_from_export(export_dir, dss_nn_last_error()) &&
              error_starts("dss_nn_controller_from_export: unknown controller id `dss_nn_controller_from_export: "
                           "unknown controller id `lqr-nn`, expected one of"),
          "from_export: last error as controller_id");
    check(!dss_nn_controller_new(scenario, dss_nn_last_error()) &&
              error_starts("dss_nn_controller_new: unknown controller id `dss_nn_controller_from_export: "
                           "unknown controller id `dss_nn_controller_from_export: "),
          "new: last error as controller_id");
    check(!dss_nn_controller_new(dss_nn_last_error(), "lqr") && error_has("dss_nn_controller_new: ") &&
              strlen(dss_nn_last_error()) < 2048,
          "new: last error as scenario_path");
    check(!dss_nn_controller_from_export(dss_nn_last_error(), "lqr") && error_has("controller.json"),
          "from_export: last error as export_dir");

    /* queries and free on NULL */
    check(dss_nn_controller_n_excitations(NULL) == 0 && dss_nn_controller_n_outputs(NULL) == 0 &&
              dss_nn_controller_n_inputs(NULL) == 0 && isnan(dss_nn_controller_sample_time(NULL)),
          "queries on NULL: 0 and NaN");
    dss_nn_controller_free(NULL);
    check(1, "free(NULL) is a no-op");
    check(dss_nn_controller_reset(NULL) == DSS_NN_ERR_NULL_CONTROLLER, "reset(NULL)");

    DssNnController *c = dss_nn_controller_from_export(export_dir, "lqr-nn-emod");
    check(c != NULL, "from_export: lqr-nn-emod loads");
    if (!c) return failures;
    check(dss_nn_controller_n_excitations(c) == 2 && dss_nn_controller_n_outputs(c) == 2 &&
              dss_nn_controller_n_inputs(c) == 2 && dss_nn_controller_sample_time(c) == 0.001,
          "dimensions 2, 2, 2 and ts = 1 ms");

    double d[2] = {1e-3, -1e-3}, y[2] = {1e-4, 2e-4}, u[2] = {7, 7}, uf[2] = {7, 7};
    check(dss_nn_controller_step(NULL, d, 2, y, 2, u, 2, uf, 2) == DSS_NN_ERR_NULL_CONTROLLER,
          "step: NULL controller");
    check(dss_nn_controller_step(c, NULL, 2, y, 2, u, 2, uf, 2) == DSS_NN_ERR_NULL_POINTER &&
              error_has("d is NULL"),
          "step: NULL d");
    check(dss_nn_controller_step(c, d, 2, NULL, 2, u, 2, uf, 2) == DSS_NN_ERR_NULL_POINTER, "step: NULL y");
    check(dss_nn_controller_step(c, d, 2, y, 2, NULL, 2, uf, 2) == DSS_NN_ERR_NULL_POINTER, "step: NULL u");
    check(dss_nn_controller_step(c, d, 2, y, 2, u, 2, NULL, 2) == DSS_NN_ERR_NULL_POINTER, "step: NULL uf");
    check(dss_nn_controller_step(c, d, 3, y, 2, u, 2, uf, 2) == DSS_NN_ERR_LENGTH &&
              error_has("nd = 3, the controller has 2"),
          "step: wrong nd");
    check(dss_nn_controller_step(c, d, 2, y, 1, u, 2, uf, 2) == DSS_NN_ERR_LENGTH, "step: wrong ny");
    check(dss_nn_controller_step(c, d, 2, y, 2, u, 0, uf, 2) == DSS_NN_ERR_LENGTH, "step: wrong nu");
    check(dss_nn_controller_step(c, d, 2, y, 2, u, 2, uf, 5) == DSS_NN_ERR_LENGTH, "step: wrong nuf");
    check(u[0] == 7 && uf[1] == 7, "argument errors leave the outputs untouched");

    double bad[2] = {NAN, 0.0};
    check(dss_nn_controller_step(c, bad, 2, y, 2, u, 2, uf, 2) == DSS_NN_NON_FINITE_INPUT &&
              error_has("non-finite input d[0]") && u[0] == 0 && uf[0] == 0,
          "step: NaN in d -> status 1, the last good (zero) output");
    double inf_y[2] = {0.0, INFINITY};
    check(dss_nn_controller_step(c, d, 2, inf_y, 2, u, 2, uf, 2) == DSS_NN_NON_FINITE_INPUT &&
              error_has("non-finite input y[1]"),
          "step: inf in y -> status 1");
    check(dss_nn_controller_step(c, d, 2, y, 2, u, 2, uf, 2) == DSS_NN_OK && isfinite(u[0]),
          "step: good sample");
    double io[2] = {1e-3, -1e-3};
    check(dss_nn_controller_step(c, io, 2, y, 2, io, 2, io, 2) == DSS_NN_OK && isfinite(io[0]),
          "step: outputs aliasing an input and each other");
    check(dss_nn_controller_reset(c) == DSS_NN_OK, "reset");
    dss_nn_controller_free(c);

    /* diverging weights: a weight bound of 1e-9 is passed within a few samples */
    DssNnController *t = dss_nn_controller_from_export(tiny, "lqr-nn-emod");
    check(t != NULL, "from_export: tiny weight bound loads");
    if (t) {
        int st = DSS_NN_OK, k;
        for (k = 0; k < 1000 && st == DSS_NN_OK; k++) st = dss_nn_controller_step(t, d, 2, y, 2, u, 2, uf, 2);
        check(st == DSS_NN_NN_DIVERGED && error_has("weight") && isfinite(u[0]) && isfinite(u[1]),
              "step: weights beyond the bound -> status 2, finite u");
        st = dss_nn_controller_step(t, d, 2, y, 2, u, 2, uf, 2);
        check(st == DSS_NN_NN_DIVERGED, "step: still status 2 next sample (state kept)");
        dss_nn_controller_free(t);
    }
    printf("%d failure(s)\n", failures);
    return failures;
}
