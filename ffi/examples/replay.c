/*
 * replay.c: replay a recorded d, y sequence through the dss-nn C API and write u.
 *
 *   replay --scenario SCENARIO.toml ID IN.csv OUT.csv
 *   replay --export   EXPORT_DIR    ID IN.csv OUT.csv
 *
 * IN.csv is a time series written by `dss-nn run` (timeseries-<id>.csv): a header line,
 * then one line per sample; the columns d1..d<nd> and y1..y<ny> are read (any order, other
 * columns ignored). OUT.csv gets the header u1,..,u<nu>,uf1,..,uf<nu>,status and one line per
 * sample, every number with 17 significant digits (parses back to the same double).
 *
 * The loop is what a real-time target does: create the controller once (allocates, reads
 * files), then per sample one dss_nn_controller_step (no allocation), then free.
 * Exit status: 0 ok, 1 usage or I/O error, 2 the controller could not be created,
 * 3 a step returned an argument error.
 *
 * Build (from the repository root, after `cargo build --release -p dss-nn-ffi`):
 *   cc -std=c99 -O2 -Iffi/include ffi/examples/replay.c target/release/libdss_nn_ffi.a \
 *      -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o replay
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dss_nn.h"

#define MAX_LINE 65536
#define MAX_COLS 256
#define MAX_CH 16

static int split(char *line, char **fields, int max) {
    int n = 0;
    char *p = line;
    while (n < max) {
        fields[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma) break;
        *comma = '\0';
        p = comma + 1;
    }
    /* strip the line end of the last field */
    char *last = fields[n - 1];
    last[strcspn(last, "\r\n")] = '\0';
    return n;
}

int main(int argc, char **argv) {
    if (argc != 6 || (strcmp(argv[1], "--scenario") != 0 && strcmp(argv[1], "--export") != 0)) {
        fprintf(stderr, "usage: %s --scenario FILE | --export DIR  ID IN.csv OUT.csv\n", argv[0]);
        return 1;
    }
    const char *id = argv[3];
    DssNnController *c = strcmp(argv[1], "--scenario") == 0
                             ? dss_nn_controller_new(argv[2], id)
                             : dss_nn_controller_from_export(argv[2], id);
    if (!c) {
        fprintf(stderr, "replay: %s\n", dss_nn_last_error());
        return 2;
    }
    size_t nd = dss_nn_controller_n_excitations(c);
    size_t ny = dss_nn_controller_n_outputs(c);
    size_t nu = dss_nn_controller_n_inputs(c);
    if (nd > MAX_CH || ny > MAX_CH || nu > MAX_CH) {
        fprintf(stderr, "replay: more than %d channels\n", MAX_CH);
        dss_nn_controller_free(c);
        return 1;
    }
    FILE *in = fopen(argv[4], "r");
    FILE *out = fopen(argv[5], "w");
    if (!in || !out) {
        fprintf(stderr, "replay: cannot open %s\n", !in ? argv[4] : argv[5]);
        dss_nn_controller_free(c);
        return 1;
    }
    static char line[MAX_LINE];
    char *fields[MAX_COLS];
    int col_d[MAX_CH], col_y[MAX_CH];
    if (!fgets(line, sizeof line, in)) {
        fprintf(stderr, "replay: %s is empty\n", argv[4]);
        return 1;
    }
    int n = split(line, fields, MAX_COLS);
    for (size_t i = 0; i < nd || i < ny; i++) {
        char name[32];
        if (i < nd) {
            snprintf(name, sizeof name, "d%zu", i + 1);
            col_d[i] = -1;
            for (int j = 0; j < n; j++)
                if (strcmp(fields[j], name) == 0) col_d[i] = j;
            if (col_d[i] < 0) {
                fprintf(stderr, "replay: %s has no column %s\n", argv[4], name);
                return 1;
            }
        }
        if (i < ny) {
            snprintf(name, sizeof name, "y%zu", i + 1);
            col_y[i] = -1;
            for (int j = 0; j < n; j++)
                if (strcmp(fields[j], name) == 0) col_y[i] = j;
            if (col_y[i] < 0) {
                fprintf(stderr, "replay: %s has no column %s\n", argv[4], name);
                return 1;
            }
        }
    }
    for (size_t i = 0; i < nu; i++) fprintf(out, "u%zu,", i + 1);
    for (size_t i = 0; i < nu; i++) fprintf(out, "uf%zu,", i + 1);
    fprintf(out, "status\n");

    double d[MAX_CH], y[MAX_CH], u[MAX_CH], uf[MAX_CH];
    long row = 1;
    while (fgets(line, sizeof line, in)) {
        row++;
        int m = split(line, fields, MAX_COLS);
        if (m != n) {
            fprintf(stderr, "replay: %s line %ld: %d columns, expected %d\n", argv[4], row, m, n);
            return 1;
        }
        for (size_t i = 0; i < nd; i++) d[i] = strtod(fields[col_d[i]], NULL);
        for (size_t i = 0; i < ny; i++) y[i] = strtod(fields[col_y[i]], NULL);
        int st = dss_nn_controller_step(c, d, nd, y, ny, u, nu, uf, nu);
        if (st < 0) {
            fprintf(stderr, "replay: line %ld: %s\n", row, dss_nn_last_error());
            dss_nn_controller_free(c);
            return 3;
        }
        for (size_t i = 0; i < nu; i++) fprintf(out, "%.17g,", u[i]);
        for (size_t i = 0; i < nu; i++) fprintf(out, "%.17g,", uf[i]);
        fprintf(out, "%d\n", st);
    }
    fclose(in);
    if (fclose(out) != 0) {
        fprintf(stderr, "replay: writing %s failed\n", argv[5]);
        dss_nn_controller_free(c);
        return 1;
    }
    dss_nn_controller_free(c);
    return 0;
}
