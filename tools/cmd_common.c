/* cmd_common.c - argument helpers shared by the subcommands. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_priv.h"
#include "cmd_priv.h"

/* Parses one finite number ending at a ',' or the end of the string. */
static int parse_number(const char **s, double *out, char end)
{
    char *e;
    errno = 0;
    double v = strtod(*s, &e);
    if (e == *s || errno == ERANGE || !isfinite(v) || *e != end)
        return -1;
    *out = v;
    *s = end ? e + 1 : e;
    return 0;
}

int cmd_parse_place(const char *arg, char *name, unsigned long name_len,
                    double *x, double *y, double *yaw_rad)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (unsigned long)(eq - arg) >= name_len)
        return -1;
    memcpy(name, arg, (size_t)(eq - arg));
    name[eq - arg] = '\0';
    const char *s = eq + 1;
    double yaw_deg;
    if (parse_number(&s, x, ',') || parse_number(&s, y, ',') || parse_number(&s, &yaw_deg, '\0'))
        return -1;
    *yaw_rad = yaw_deg * (M_PI / 180.0);
    return 0;
}

double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
