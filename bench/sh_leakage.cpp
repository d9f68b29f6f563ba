// SPDX-License-Identifier: Apache-2.0
// Prints the white-furnace leakage of every layout (the table in docs/sh.md): sh_leakage
#include <probe/sh.h>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <vector>
using namespace probe;
int main() {
    struct C {
        const char* name;
        Layout l;
        LatLongConvention c;
        int n;
    };
    for (C c : {C{"openexr latlong H=", Layout::LatLong, LatLongConvention::OpenExr, 0},
                C{"hcross face=", Layout::HCross, LatLongConvention::Gltf, 0},
                C{"exrcube face=", Layout::ExrCube, LatLongConvention::Gltf, 0},
                C{"angular N=", Layout::Angular, LatLongConvention::Gltf, 0},
                C{"mirrorball N=", Layout::MirrorBall, LatLongConvention::Gltf, 0},
                C{"gltf latlong H=", Layout::LatLong, LatLongConvention::Gltf, 0}}) {
        for (int n : {32, 64, 128, 256}) {
            EnvLayout e{c.l, c.c, 0, 0};
            if (c.l == Layout::LatLong) {
                e.width = 2 * n;
                e.height = n;
            } else if (c.l == Layout::HCross) {
                e.width = 4 * n;
                e.height = 3 * n;
            } else if (c.l == Layout::ExrCube) {
                e.width = n;
                e.height = 6 * n;
            } else {
                e.width = n;
                e.height = n;
            }
            std::vector<float> img(size_t(e.width) * e.height * 3, 1.0f);
            ProjectOptions o;
            o.order = 4;
            auto r = projectSh(e, img.data(), o);
            double l00 = r->rgb[0].x, b12 = 0, b4 = 0;
            for (int i = 1; i < 9; ++i) b12 = std::max(b12, std::abs(r->rgb[i].x) / l00);
            for (int i = 9; i < 25; ++i) b4 = std::max(b4, std::abs(r->rgb[i].x) / l00);
            printf("%s%d: L00 rel err %.2e, max|L_lm|/L00 l=1..2 %.2e, l=3..4 %.2e\n", c.name, n,
                   l00 / (2 * std::sqrt(std::numbers::pi)) - 1, b12, b4);
        }
    }
}
