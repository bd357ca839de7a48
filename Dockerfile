# Lakewatch in a container: the same steps as on a fresh Debian 12 machine.
# (No Docker engine runs on the development machines; keep this a mirror of
# scripts/setup and the Makefile so that what CI tests is what the image runs.)
FROM debian:12

WORKDIR /opt/lakewatch
COPY scripts/setup scripts/setup
RUN scripts/setup && rm -rf /var/lib/apt/lists/*

COPY . .
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAKEWATCH_TESTS=OFF -DLAKEWATCH_BENCH=OFF \
      -DLAKEWATCH_MAPS_DIR=/opt/lakewatch/maps \
 && cmake --build build -j "$(nproc)"

# Until the dashboard server exists, the image's job is one mission on the built-in map.
ENTRYPOINT ["/opt/lakewatch/build/lakewatch"]
CMD ["mission", "--map", "ypacarai"]
