/*
 * rths_loop.c: the computational side of a real-time hybrid simulation (RTHS) through the
 * dss-nn C API, run against the simulated transfer system.
 *
 *   rths_loop EXPORT_DIR CONTROLLER_ID SCENARIO.toml OUT.csv
 *
 * EXPORT_DIR is written by `dss-nn design SCENARIO.toml --export EXPORT_DIR` for a component
 * plant (plant = "components"): the controller CONTROLLER_ID (a DSS controller or pi-lead)
 * and the numerical substructure are loaded from it, as a real-time target loads them. The
 * transfer system, its sensors and the excitation come from SCENARIO.toml through the
 * dss_nn_truth_* object, which stands in for the rig off-target (on a rig: the servo-
 * hydraulic actuator, the specimen, the LVDT and load cell, and the record to apply).
 *
 * Per sample k (t_k = k ts), in the order of `dss-nn run`:
 *   1. d(t_k), d(t_k + ts/2), d(t_k + ts) of the excitation;
 *   2. measure z2[k] (specimen displacement, m) and f[k] (interface force, N);
 *   3. the numerical substructure's step: its outputs z1[k] (m; the interface first, the
 *      target displacement), the target state and the reference structure at t_k, then its
 *      state advanced with the delayed force;
 *   4. the controller: y = z1 - z2, u[k] from d and y (pi-lead: from z1 and z2);
 *   5. unless k is the last sample, u[k] held over [t_k, t_{k+1}) by the transfer system.
 *
 * OUT.csv has the columns t, d1.., z1_1.., z2_1.., y1.., u1.., uf1.., yn_<i>.. (the other
 * outputs of the numerical substructure) and xr_1.. (the reference structure), named as in
 * `dss-nn run`'s timeseries-<id>.csv, every number with 17 significant digits (parses back
 * to the same double). With the same scenario, the values equal the run's bit for bit.
 *
 * Exit status: 0 ok, 1 usage or I/O error, 2 an object could not be created or the objects
 * do not fit together, 3 a step failed (its status and message on stderr), 4 the transfer
 * system failed (a limit exceeded: the test stops, the rows so far are written).
 *
 * Build (from the repository root, after `cargo build --release -p dss-nn-ffi`):
 *   cc -std=c99 -O2 -Iffi/include ffi/examples/rths_loop.c target/release/libdss_nn_ffi.a \
 *      -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o rths_loop
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dss_nn.h"

#define MAX_CH 64

static void row(FILE *out, const double *v, size_t n) {
    for (size_t i = 0; i < n; i++) fprintf(out, ",%.17g", v[i]);
}

static void header(FILE *out, const char *name, size_t first, size_t n) {
    for (size_t i = 0; i < n; i++) fprintf(out, ",%s%zu", name, first + i);
}

int main(int argc, char **argv) {
    if (argc != 5) {
        fprintf(stderr, "usage: %s EXPORT_DIR CONTROLLER_ID SCENARIO.toml OUT.csv\n", argv[0]);
        return 1;
    }
    int code = 0;
    DssNnController *c = dss_nn_controller_from_export(argv[1], argv[2]);
    DssNnSubstructure *s = c ? dss_nn_substructure_load(argv[1]) : NULL;
    DssNnTruth *rig = s ? dss_nn_truth_new(argv[3]) : NULL;
    FILE *out = NULL;
    if (!rig) {
        fprintf(stderr, "rths_loop: %s\n", dss_nn_last_error());
        code = 2;
        goto done;
    }
    const int tracking = strcmp(dss_nn_controller_id(c), "pi-lead") == 0;
    const size_t nd = dss_nn_substructure_n_excitations(s);
    const size_t nf = dss_nn_substructure_n_interface(s);
    const size_t nout = dss_nn_substructure_n_outputs(s);
    const size_t nt = dss_nn_substructure_n_target(s);
    const size_t nr = dss_nn_substructure_n_reference(s);
    const size_t nu = dss_nn_controller_n_inputs(c);
    const size_t nct = dss_nn_controller_n_target(c);
    const double ts = dss_nn_substructure_sample_time(s);
    if (nd > MAX_CH || nout > MAX_CH || nt > MAX_CH || nr > MAX_CH || nu != nf ||
        dss_nn_truth_n_channels(rig) != nf || dss_nn_truth_n_excitations(rig) != nd ||
        dss_nn_controller_n_outputs(c) != nf ||
        (!tracking && dss_nn_controller_n_excitations(c) != nd) || nct > nt ||
        dss_nn_controller_sample_time(c) != ts) {
        fprintf(stderr,
                "rths_loop: the controller, the substructure and the scenario do not fit "
                "(channels or sample time)\n");
        code = 2;
        goto done;
    }
    out = fopen(argv[4], "w");
    if (!out) {
        fprintf(stderr, "rths_loop: cannot open %s\n", argv[4]);
        code = 1;
        goto done;
    }
    fprintf(out, "t");
    header(out, "d", 1, nd);
    header(out, "z1_", 1, nf);
    header(out, "z2_", 1, nf);
    header(out, "y", 1, nf);
    header(out, "u", 1, nu);
    header(out, "uf", 1, nu);
    header(out, "yn_", nf + 1, nout - nf);
    header(out, "xr_", 1, nr);
    fprintf(out, "\n");

    double d0[MAX_CH], dm[MAX_CH], d1[MAX_CH], z1[MAX_CH], target[MAX_CH], ref[MAX_CH];
    double z2[MAX_CH], f[MAX_CH], y[MAX_CH], u[MAX_CH], uf[MAX_CH];
    const size_t n = (size_t)round(dss_nn_truth_duration(rig) / ts);
    for (size_t k = 0; k <= n; k++) {
        const double t = (double)k * ts;
        int st = dss_nn_truth_excitation(rig, t, d0, nd);
        if (st == 0) st = dss_nn_truth_excitation(rig, t + 0.5 * ts, dm, nd);
        if (st == 0) st = dss_nn_truth_excitation(rig, t + ts, d1, nd);
        if (st == 0) st = dss_nn_truth_measure(rig, z2, nf, f, nf);
        if (st == 0)
            st = dss_nn_substructure_step(s, d0, dm, d1, nd, f, nf, z1, nout, target, nt, ref,
                                          nr);
        if (st == 0) {
            for (size_t i = 0; i < nf; i++) y[i] = z1[i] - z2[i];
            if (tracking) {
                st = dss_nn_controller_step_tracking(c, z1, nf, z2, nf, u, nu);
                for (size_t i = 0; i < nu; i++) uf[i] = 0.0;
            } else {
                /* the inverse compensator reads [x_t; v_t], the first 2 nf target values */
                st = dss_nn_controller_step_target(c, d0, nd, y, nf, target, nct, u, nu, uf, nu);
            }
        }
        if (st != 0) {
            fprintf(stderr, "rths_loop: sample %zu: status %d: %s\n", k, st,
                    dss_nn_last_error());
            code = 3;
            break;
        }
        fprintf(out, "%.17g", t);
        row(out, d0, nd);
        row(out, z1, nf);
        row(out, z2, nf);
        row(out, y, nf);
        row(out, u, nu);
        row(out, uf, nu);
        row(out, z1 + nf, nout - nf);
        row(out, ref, nr);
        fprintf(out, "\n");
        if (k == n) break;
        st = dss_nn_truth_advance(rig, u, nu);
        if (st != 0) {
            fprintf(stderr, "rths_loop: transfer system at t = %.6f s: %s\n", t + ts,
                    dss_nn_last_error());
            code = 4;
            break;
        }
    }
done:
    if (out && fclose(out) != 0 && code == 0) {
        fprintf(stderr, "rths_loop: writing %s failed\n", argv[4]);
        code = 1;
    }
    dss_nn_truth_free(rig);
    dss_nn_substructure_free(s);
    dss_nn_controller_free(c);
    return code;
}
