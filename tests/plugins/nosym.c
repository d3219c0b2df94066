/*
 * nosym.c - a shared object that is no controller plugin: it exports none of
 * the symbols sim.h asks for. test_run expects it refused, naming the first
 * symbol missing.
 */
int marie_not_a_controller(int x);

int marie_not_a_controller(int x)
{
    return x + 1;
}
