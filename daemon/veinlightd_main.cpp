// veinlightd_main.cpp - placeholder main until the service runtime lands.
#include <cstdio>

int main() {
    std::fprintf(stderr, "veinlightd: not yet implemented\n");
    return 1;
}
