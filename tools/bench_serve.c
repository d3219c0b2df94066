/*
 * bench_serve.c - serve_roundtrip_us: one lockstep exchange of the module
 * server with a C module over ipc:// (docs/protocol.md): from the tick sent
 * to the reply taken, averaged over a run of the bench's world in which
 * marie-bench-module (tools/bench_module.c, built with marie, over the C
 * client) answers every tick of its robot at the physics rate, 1 kHz, with
 * an empty reply. Each tick carries the default subscription: the cart's
 * pose, state and events.
 *
 * serve_zmq_floor_us, measured in the same run: a bare libzmq ROUTER/DEALER
 * round trip of a message of a tick's size over ipc:// between this process
 * and a child, no JSON and no simulation: what the machine's wake-ups of
 * libzmq's I/O threads cost, the floor under the exchange.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <zmq.h>

#include "bench_priv.h"
#include "serve.h"
#include "sim.h"

/* The module program: beside this one (the build tree), else in
   BINDIR/../libexec/marie (an installed prefix). 0, or -1. */
static int find_module(char *path, size_t len)
{
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return -1;
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    *slash = '\0';
    snprintf(path, len, "%s/marie-bench-module", exe);
    if (access(path, X_OK) == 0)
        return 0;
    snprintf(path, len, "%s/../libexec/marie/marie-bench-module", exe);
    return access(path, X_OK) == 0 ? 0 : -1;
}

/* The bare round trip, us, over about `seconds`; NAN on failure. */
static double zmq_floor(const char *dir, double seconds)
{
    char ep[4200];
    snprintf(ep, sizeof ep, "ipc://%s/floor.sock", dir);
    enum { SIZE = 400 };
    char msg[SIZE];
    memset(msg, 'x', sizeof msg);
    void *ctx = zmq_ctx_new();
    void *s = ctx ? zmq_socket(ctx, ZMQ_ROUTER) : NULL;
    int linger = 0;
    if (!s || zmq_setsockopt(s, ZMQ_LINGER, &linger, sizeof linger) || zmq_bind(s, ep)) {
        if (s)
            zmq_close(s);
        if (ctx)
            zmq_ctx_term(ctx);
        return NAN;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        /* The child echoes until it is sent an empty message. */
        void *cc = zmq_ctx_new(), *d = zmq_socket(cc, ZMQ_DEALER);
        char b[SIZE];
        int n = 1;
        if (d && zmq_connect(d, ep) == 0 && zmq_send(d, "", 0, 0) == 0)
            while ((n = zmq_recv(d, b, sizeof b, 0)) > 0)
                if (zmq_send(d, b, (size_t)n, 0) < 0)
                    break;
        _exit(n == 0 ? 0 : 1);
    }
    char id[256], b[SIZE];
    double us = NAN;
    int il = pid > 0 ? zmq_recv(s, id, sizeof id, 0) : -1;
    if (il > 0 && zmq_recv(s, b, sizeof b, 0) == 0) {
        long n = 0;
        double t0 = bench_now(), t = t0;
        while (n < 1000 || t - t0 < seconds) {
            if (zmq_send(s, id, (size_t)il, ZMQ_SNDMORE) < 0 || zmq_send(s, msg, SIZE, 0) < 0 ||
                zmq_recv(s, id, sizeof id, 0) < 0 || zmq_recv(s, b, sizeof b, 0) != SIZE)
                break;
            if (++n % 256 == 0)
                t = bench_now();
        }
        t = bench_now();
        if (n >= 1000)
            us = 1e6 * (t - t0) / (double)n;
        zmq_send(s, id, (size_t)il, ZMQ_SNDMORE);
        zmq_send(s, "", 0, 0);
    }
    if (pid > 0)
        waitpid(pid, NULL, 0);
    zmq_close(s);
    zmq_ctx_term(ctx);
    return us;
}

int bench_serve(bench_report *r)
{
    char module[PATH_MAX + 64], dir[] = "/tmp/marie-bench-serve.XXXXXX";
    if (find_module(module, sizeof module)) {
        fprintf(stderr, "bench: serve_roundtrip_us skipped: no marie-bench-module beside marie\n");
        return 0;
    }
    if (!mkdtemp(dir))
        return -1;
    char path[4200], out[4200], err[4096];
    snprintf(path, sizeof path, "%s/scenario.yaml", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    double duration = fmax(1.0, 2.0 * r->seconds);
    fprintf(f,
            "world: \"%s\"\nduration: %g\nsensors: {log: false}\nmodules:\n"
            "  - {name: bench, command: [\"%s\"], rate: 1000, timeout: 60}\n",
            r->world, duration, module);
    fclose(f);
    sim_scenario sc;
    world_db w = {0};
    int rc = -1;
    if (sim_scenario_load(path, &sc, err, sizeof err)) {
        fprintf(stderr, "bench: serve: %s\n", err);
        goto done;
    }
    if (sim_scenario_load_world(&sc, &w, err, sizeof err) || w.nrobots < 1) {
        fprintf(stderr, "bench: serve: %s\n", w.nrobots < 1 ? "the world has no robot" : err);
        sim_scenario_free(&sc);
        goto done;
    }
    snprintf(sc.modules[0].robot, sizeof sc.modules[0].robot, "%s", w.robots[0].name);
    if (sim_scenario_bind(&sc, &w, err, sizeof err)) {
        fprintf(stderr, "bench: serve: %s\n", err);
    } else {
        sim_run_def rd = sim_run_default_def();
        rd.out_dir = out;
        serve_def sd = serve_default_def();
        sim_run_result res;
        if (serve_run(&sc, &w, &rd, &sd, &res, err, sizeof err))
            fprintf(stderr, "bench: serve: %s\n", err);
        else if (sd.exchanges > 0) {
            r->serve_roundtrip_us = 1e6 * sd.exchange_wall / (double)sd.exchanges;
            r->serve_zmq_floor_us = zmq_floor(dir, fmin(1.0, r->seconds));
            rc = 0;
        }
    }
    world_free(&w);
    sim_scenario_free(&sc);
done : {
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd))
        fprintf(stderr, "bench: serve: %s not removed\n", dir);
}
    return rc;
}
