/*
 * pmc_error.c - the driver's error codes in words. Board-independent: the
 * module client (vcart/client/), which implements pmc.h on its own proxy
 * boards, compiles it too.
 */
#include "pmc.h"

const char *pmc_strerror(int code)
{
    switch (code) {
    case PMC_OK:
        return "no error";
    case PMC_E_AXIS:
        return "no such axis on the PMC board";
    case PMC_E_RANGE:
        return "value outside what the LM628's registers hold";
    case PMC_E_NAN:
        return "value is NaN or infinite";
    case PMC_E_STATE:
        return "command not allowed in the axis's present mode";
    default:
        return "unknown PMC error";
    }
}
