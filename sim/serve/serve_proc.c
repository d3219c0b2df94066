/*
 * serve_proc.c - the modules' processes: started with the endpoint in
 * their environment and their output in a file of the run, watched for
 * their end, and ended (SIGTERM, then SIGKILL) when they outstay the run.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "serve_priv.h"

extern char **environ;

double sv_wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The environment with the three variables of the protocol set (replacing
   any of the same names). NULL when out of memory. */
static char **module_env(const char *endpoint, const char *module, const char *robot)
{
    size_t n = 0;
    while (environ && environ[n])
        n++;
    char **env = calloc(n + 4, sizeof *env);
    if (!env)
        return NULL;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (strncmp(environ[i], "MARIE_ENDPOINT=", 15) &&
            strncmp(environ[i], "MARIE_MODULE=", 13) && strncmp(environ[i], "MARIE_ROBOT=", 12))
            env[k++] = environ[i];
    const char *keys[3] = {"MARIE_ENDPOINT", "MARIE_MODULE", "MARIE_ROBOT"};
    const char *vals[3] = {endpoint, module, robot};
    for (int i = 0; i < 3; i++) {
        size_t len = strlen(keys[i]) + strlen(vals[i]) + 2;
        char *kv = malloc(len);
        if (!kv) {
            for (size_t j = k - (size_t)i; j < k; j++)
                free(env[j]);
            free(env);
            return NULL;
        }
        snprintf(kv, len, "%s=%s", keys[i], vals[i]);
        env[k++] = kv;
    }
    env[k] = NULL;
    return env;
}

pid_t sv_spawn(char *const *argv, const char *endpoint, const char *module, const char *robot,
               int outfd, char *err, size_t errlen)
{
    char **env = module_env(endpoint, module, robot);
    if (!env) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, outfd, 1);
    posix_spawn_file_actions_adddup2(&fa, outfd, 2);
    pid_t pid = -1;
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, env);
    posix_spawn_file_actions_destroy(&fa);
    size_t n = 0;
    while (env[n])
        n++;
    for (size_t i = n - 3; i < n; i++)
        free(env[i]);
    free(env);
    if (rc) {
        snprintf(err, errlen, "cannot start %s: %s", argv[0], strerror(rc));
        return -1;
    }
    return pid;
}

int sv_reaped(pid_t pid, char *why, size_t len)
{
    int status = 0;
    pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == 0 || (r < 0 && errno == EINTR))
        return 0;
    if (r < 0)
        snprintf(why, len, "ended (it cannot be waited for: %s)", strerror(errno));
    else if (WIFSIGNALED(status))
        snprintf(why, len, "killed by signal %d", WTERMSIG(status));
    else
        snprintf(why, len, "exited with status %d", WEXITSTATUS(status));
    return 1;
}

/* Waits up to s seconds for pid's end: 1 when it ended. */
static int wait_end(pid_t pid, double s)
{
    char why[64];
    for (double t0 = sv_wall(); sv_wall() - t0 < s;) {
        if (sv_reaped(pid, why, sizeof why))
            return 1;
        nanosleep(&(struct timespec){0, 5000000}, NULL);
    }
    return sv_reaped(pid, why, sizeof why);
}

void sv_end_process(pid_t pid, double grace)
{
    if (pid <= 0 || wait_end(pid, grace))
        return;
    kill(pid, SIGTERM);
    if (wait_end(pid, grace))
        return;
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
}
