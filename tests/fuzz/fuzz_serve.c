/*
 * fuzz_serve.c - the module server's message parser (docs/protocol.md):
 * serve_parse_message() on any bytes. Its contract: 0 for a valid hello,
 * reply or bye, else -1 with one of the protocol's error codes and a
 * message; never a crash, whatever the size (over 65536 bytes is refused
 * unread) or the nesting.
 */
#include <string.h>

#include "fuzz_priv.h"
#include "serve.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char code[32] = "", err[2048] = "";
    int rc = serve_parse_message((const char *)data, size, code, sizeof code, err, sizeof err);
    fuzz_check(rc, err, "serve_parse_message");
    if (rc && strcmp(code, "oversized") && strcmp(code, "malformed") && strcmp(code, "invalid"))
        fuzz_fail("serve_parse_message", "an error code the protocol does not have");
    if (size > MARIE_PROTO_MAX_BYTES && (rc == 0 || strcmp(code, "oversized")))
        fuzz_fail("serve_parse_message", "a message over the size limit not refused as such");
    return 0;
}
