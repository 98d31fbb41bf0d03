// scripts/ab: the dense2d scene of bench/dem_dense.cpp from two source trees (A, B;
// half.cpp) stepped in turns of 100 steps in one process, so that both see the same
// spells of a shared machine (whose speed drifts by tens of percent within minutes, too
// much for runs of two programs one after the other). Prints both costs per
// particle-step, B/A, and both centres of mass (equal to every digit when B changes no
// bit). Usage: ab <packing .data file> [steps, default 3000]; OMP_NUM_THREADS=1 for one
// thread.
#include <chrono>
#include <cstdio>
#include <cstdlib>

void* dfA_make(const char*);
void dfA_step(void*, long);
double dfA_ycm(void*);
void* dfB_make(const char*);
void dfB_step(void*, long);
double dfB_ycm(void*);

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: ab <packing .data file> [steps]\n");
        return 2;
    }
    const long steps = argc > 2 ? std::atol(argv[2]) : 3000, turn = 100;
    void* a = dfA_make(argv[1]);
    void* b = dfB_make(argv[1]);
    double ta = 0, tb = 0;
    long n = 0;
    for (long s0 = 0; s0 < steps; s0 += turn) {
        // A first on even turns, B first on odd ones
        for (int k = 0; k < 2; ++k) {
            const bool first_a = (s0 / turn) % 2 == 0;
            const bool is_a = first_a == (k == 0);
            const auto t0 = std::chrono::steady_clock::now();
            for (long s = s0; s < s0 + turn; ++s) is_a ? dfA_step(a, s) : dfB_step(b, s);
            (is_a ? ta : tb) += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        n = s0 + turn;
    }
    std::printf("A %.4f ms/step  B %.4f ms/step  B/A %.4f  y_cm A %.17g B %.17g\n", 1e3 * ta / double(n),
                1e3 * tb / double(n), tb / ta, dfA_ycm(a), dfB_ycm(b));
}
