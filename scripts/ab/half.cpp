// One half of scripts/ab: bench/dem_dense.cpp of one source tree compiled under a
// namespace of its own (AB_NS for dfcouple, AB_BENCH for bench), so that two trees'
// DEM code can live in one program and be stepped in turns (main.cpp). It exposes the
// bench's scene (make_scene, loop_step) through three plain functions.
#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define dfcouple AB_NS
#define bench AB_BENCH
#define main CAT(AB_NS, _bench_main)
#include "dem_dense.cpp"
#undef main

void* CAT(AB_NS, _make)(const char* file) { return make_scene(file).release(); }
void CAT(AB_NS, _step)(void* scene, long step) { loop_step(*static_cast<Dense*>(scene), step); }
double CAT(AB_NS, _ycm)(void* scene) {
    const Dense& d = *static_cast<const Dense*>(scene);
    double m = 0, my = 0;
    for (std::size_t b = 0; b < d.body_count(); ++b) {
        m += d.mass(b);
        my += d.mass(b) * d.position(b).y();
    }
    return my / m;
}
