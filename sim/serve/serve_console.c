/*
 * serve_console.c - the console's end of the connection (docs/protocol.md,
 * "Consoles"): one DEALER socket connected to a `marie serve --console`,
 * whole messages sent and taken as text. What the messages say is the
 * console's business (tools/repl_connect.c); this keeps ZeroMQ inside the
 * serve layer.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

#include "serve.h"

/* Wall-clock slice of a wait, ms. */
#define SLICE_MS 100

struct serve_console {
    void *zctx, *sock;
};

void serve_console_close(serve_console *c)
{
    if (!c)
        return;
    if (c->sock)
        zmq_close(c->sock);
    if (c->zctx)
        zmq_ctx_term(c->zctx);
    free(c);
}

serve_console *serve_console_connect(const char *endpoint, char *err, size_t errlen)
{
    if (serve_check_endpoint(endpoint, true, err, errlen))
        return NULL;
    serve_console *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    /* What was sent last (a bye) is delivered before the socket goes. */
    int linger = 2000;
    if (!(c->zctx = zmq_ctx_new()) || !(c->sock = zmq_socket(c->zctx, ZMQ_DEALER)) ||
        zmq_setsockopt(c->sock, ZMQ_LINGER, &linger, sizeof linger) ||
        zmq_connect(c->sock, endpoint)) {
        snprintf(err, errlen, "cannot connect to %s: %s", endpoint, zmq_strerror(errno));
        serve_console_close(c);
        return NULL;
    }
    return c;
}

int serve_console_send(serve_console *c, const char *text, size_t len)
{
    return zmq_send(c->sock, text, len, 0) < 0 ? -1 : 0;
}

char *serve_console_recv(serve_console *c, double timeout, size_t *len)
{
    zmq_pollitem_t it = {.socket = c->sock, .events = ZMQ_POLLIN};
    for (double waited = 0; timeout < 0 || waited < timeout; waited += SLICE_MS / 1000.0) {
        if (zmq_poll(&it, 1, SLICE_MS) < 0 && errno != EINTR)
            return NULL;
        if (!(it.revents & ZMQ_POLLIN))
            continue;
        zmq_msg_t m;
        zmq_msg_init(&m);
        if (zmq_msg_recv(&m, c->sock, 0) < 0) {
            zmq_msg_close(&m);
            return NULL;
        }
        size_t n = zmq_msg_size(&m);
        char *text = malloc(n + 1);
        if (text) {
            memcpy(text, zmq_msg_data(&m), n);
            text[n] = '\0';
            *len = n;
        }
        zmq_msg_close(&m);
        return text;
    }
    return NULL;
}
