/*
 * raw_module.c - a module for tests/test_serve.c that speaks the protocol
 * over libzmq directly, to send what the C client never would: at its
 * first tick a message that is not JSON, then one of 70000 bytes, then a
 * reply of an unknown call, each of which must be answered with an error
 * (printed as "error CODE" on stderr), then a valid reply; later ticks get
 * empty replies.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zmq.h>

/* Receives one message as text (at most len - 1 bytes kept). */
static int recv_text(void *sock, char *buf, size_t len)
{
    int n = zmq_recv(sock, buf, len - 1, 0);
    if (n < 0)
        return -1;
    buf[(size_t)n < len - 1 ? (size_t)n : len - 1] = '\0';
    return 0;
}

static void send_text(void *sock, const char *s, size_t n)
{
    zmq_send(sock, s, n, 0);
}

/* Expects an error message: prints its code. */
static int expect_error(void *sock, char *buf, size_t len)
{
    if (recv_text(sock, buf, len))
        return -1;
    const char *code = strstr(buf, "\"code\":\"");
    if (!strstr(buf, "\"type\":\"error\"") || !code) {
        fprintf(stderr, "raw_module: expected an error, got %.200s\n", buf);
        return -1;
    }
    fprintf(stderr, "error %.*s\n", (int)strcspn(code + 8, "\""), code + 8);
    return 0;
}

int main(void)
{
    const char *ep = getenv("MARIE_ENDPOINT"), *name = getenv("MARIE_MODULE");
    if (!ep || !name)
        return 2;
    void *ctx = zmq_ctx_new(), *sock = zmq_socket(ctx, ZMQ_DEALER);
    int zero = 0;
    zmq_setsockopt(sock, ZMQ_LINGER, &zero, sizeof zero);
    zmq_connect(sock, ep);
    char *buf = malloc(1 << 20);
    char msg[256];
    int n = snprintf(msg, sizeof msg, "{\"v\":1,\"type\":\"hello\",\"name\":\"%s\"}", name);
    send_text(sock, msg, (size_t)n);
    int rc = 1;
    if (recv_text(sock, buf, 1 << 20) || !strstr(buf, "\"welcome\""))
        goto done;
    for (long long seq = 0;; seq++) {
        if (recv_text(sock, buf, 1 << 20))
            goto done;
        if (strstr(buf, "\"type\":\"end\"")) {
            rc = 0;
            goto done;
        }
        if (seq == 0) {
            send_text(sock, "this is not JSON", 16);
            if (expect_error(sock, buf, 1 << 20))
                goto done;
            char *big = malloc(70000);
            memset(big, ' ', 70000);
            memcpy(big, "{\"v\":1,\"type\":\"reply\",\"seq\":0}", 30);
            send_text(sock, big, 70000);
            free(big);
            if (expect_error(sock, buf, 1 << 20))
                goto done;
            static const char unknown[] =
                "{\"v\":1,\"type\":\"reply\",\"seq\":0,\"calls\":[{\"call\":\"fly\"}]}";
            send_text(sock, unknown, sizeof unknown - 1);
            if (expect_error(sock, buf, 1 << 20))
                goto done;
        }
        n = snprintf(msg, sizeof msg, "{\"v\":1,\"type\":\"reply\",\"seq\":%lld}", seq);
        send_text(sock, msg, (size_t)n);
    }
done:
    free(buf);
    zmq_close(sock);
    zmq_ctx_term(ctx);
    return rc;
}
