// SPDX-License-Identifier: Apache-2.0
// dense_scene: dense glTF scenes for the rasteriser benchmarks (docs/performance.md#shadowbake-against-llvmpipe),
// written into a scratch folder, never committed.
//   dense_scene heightfield|random TRIANGLES OUT.gltf
// heightfield: a 10 m × 10 m grid of two-triangle quads, y = 0.3 sin(1.7x) cos(2.3z) + 0.1 sin(7x + 3z);
// random: TRIANGLES − 2 small triangles (edges up to 5 cm) at uniform random positions and
// orientations in a 10 × 2 × 10 m box above a ground quad of 2 triangles; a fixed-seed 64-bit LCG,
// so the same command writes the same bytes everywhere. One float32 POSITION accessor and one
// uint32 index accessor in OUT.bin next to OUT.gltf; no lights (the benchmarks give --sun).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

struct Mesh {
    std::vector<float> p;  // xyz
    std::vector<std::uint32_t> idx;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    std::uint32_t vertex(float x, float y, float z) {
        const float v[3] = {x, y, z};
        for (int c = 0; c < 3; ++c) {
            p.push_back(v[c]);
            lo[c] = std::min(lo[c], v[c]);
            hi[c] = std::max(hi[c], v[c]);
        }
        return std::uint32_t(p.size() / 3 - 1);
    }
};

Mesh heightField(long long triangles) {
    // nx × nz quads with nx = 2 nz: 2 nx nz ≈ triangles.
    const long long nz = std::max(1LL, (long long)std::llround(std::sqrt(double(triangles) / 4.0)));
    const long long nx = std::max(1LL, triangles / (2 * nz));
    Mesh m;
    for (long long k = 0; k <= nz; ++k)
        for (long long i = 0; i <= nx; ++i) {
            const double x = -5.0 + 10.0 * double(i) / double(nx), z = -5.0 + 10.0 * double(k) / double(nz);
            m.vertex(float(x), float(0.3 * std::sin(1.7 * x) * std::cos(2.3 * z) + 0.1 * std::sin(7.0 * x + 3.0 * z)),
                     float(z));
        }
    auto at = [&](long long i, long long k) { return std::uint32_t(k * (nx + 1) + i); };
    for (long long k = 0; k < nz; ++k)
        for (long long i = 0; i < nx; ++i)
            for (std::uint32_t v : {at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k), at(i + 1, k + 1), at(i, k + 1)})
                m.idx.push_back(v);
    return m;
}

Mesh randomTriangles(long long triangles) {
    Mesh m;
    const std::uint32_t g[4] = {m.vertex(-5, -0.01f, -5), m.vertex(5, -0.01f, -5), m.vertex(5, -0.01f, 5),
                                m.vertex(-5, -0.01f, 5)};
    for (std::uint32_t v : {g[0], g[2], g[1], g[0], g[3], g[2]}) m.idx.push_back(v);
    std::uint64_t state = 0x9E3779B97F4A7C15ull;
    auto uniform = [&]() {  // [0, 1), Knuth's MMIX LCG, top 53 bits
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return double(state >> 11) * (1.0 / 9007199254740992.0);
    };
    for (long long t = 2; t < triangles; ++t) {
        const double cx = -5.0 + 10.0 * uniform(), cy = 2.0 * uniform(), cz = -5.0 + 10.0 * uniform();
        std::uint32_t v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = m.vertex(float(cx + 0.05 * (uniform() - 0.5)), float(cy + 0.05 * (uniform() - 0.5)),
                            float(cz + 0.05 * (uniform() - 0.5)));
        m.idx.insert(m.idx.end(), v, v + 3);
    }
    return m;
}

bool write(const Mesh& m, const std::string& gltf) {
    std::string bin = gltf.substr(0, gltf.size() - 5) + ".bin";
    const std::string bin_name = bin.substr(bin.find_last_of('/') + 1);
    const std::size_t pbytes = m.p.size() * sizeof(float), ibytes = m.idx.size() * sizeof(std::uint32_t);
    std::ofstream b(bin, std::ios::binary);
    b.write(reinterpret_cast<const char*>(m.p.data()), std::streamsize(pbytes));
    b.write(reinterpret_cast<const char*>(m.idx.data()), std::streamsize(ibytes));
    if (!b) return false;
    char json[2048];
    std::snprintf(json, sizeof json,
                  "{\"asset\":{\"version\":\"2.0\",\"generator\":\"probe bench/dense_scene\"},\"scene\":0,"
                  "\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
                  "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
                  "\"buffers\":[{\"uri\":\"%s\",\"byteLength\":%zu}],"
                  "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu,\"target\":34962},"
                  "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"target\":34963}],"
                  "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\","
                  "\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]},"
                  "{\"bufferView\":1,\"componentType\":5125,\"count\":%zu,\"type\":\"SCALAR\"}]}\n",
                  bin_name.c_str(), pbytes + ibytes, pbytes, pbytes, ibytes, m.p.size() / 3, m.lo[0], m.lo[1], m.lo[2],
                  m.hi[0], m.hi[1], m.hi[2], m.idx.size());
    std::ofstream j(gltf);
    j << json;
    return bool(j);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4 || (std::strcmp(argv[1], "heightfield") && std::strcmp(argv[1], "random")) ||
        std::string(argv[3]).size() < 6 || std::string(argv[3]).rfind(".gltf") != std::string(argv[3]).size() - 5) {
        std::fprintf(stderr, "usage: dense_scene heightfield|random TRIANGLES OUT.gltf\n");
        return 1;
    }
    const long long n = std::atoll(argv[2]);
    if (n < 3 || n > 100000000) {
        std::fprintf(stderr, "dense_scene: TRIANGLES must be in [3, 1e8]\n");
        return 1;
    }
    const Mesh m = std::strcmp(argv[1], "heightfield") == 0 ? heightField(n) : randomTriangles(n);
    if (!write(m, argv[3])) {
        std::fprintf(stderr, "dense_scene: cannot write %s\n", argv[3]);
        return 4;
    }
    std::printf("%s: %zu triangles, %zu vertices\n", argv[3], m.idx.size() / 3, m.p.size() / 3);
    return 0;
}
