# Lakewatch in a container, in two stages: the build stage installs the toolchain
# (scripts/setup --build-only) and builds the lakewatch binary; the runtime stage holds
# that binary, the web page, the maps and the bundled policies, and only the Debian
# packages whose libraries the binary loads (found by ldd in the build stage), so no
# compiler, headers, tests or browser. `make test-image` builds it with podman and checks
# the running image.
FROM docker.io/library/debian:12 AS build

WORKDIR /opt/lakewatch
COPY scripts/setup scripts/setup
RUN scripts/setup --build-only && rm -rf /var/lib/apt/lists/*

COPY CMakeLists.txt ./
COPY engine engine
COPY server server
COPY web web
COPY maps maps
COPY policies policies
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAKEWATCH_TESTS=OFF \
      -DLAKEWATCH_BENCH=OFF -DLAKEWATCH_MAPS_DIR=/opt/lakewatch/maps \
      -DLAKEWATCH_POLICIES_DIR=/opt/lakewatch/policies \
 && cmake --build build -j "$(nproc)" --target lakewatch \
 && strip build/lakewatch
# The packages that own the libraries the binary loads (and the font the figures use).
RUN for lib in $(ldd build/lakewatch | awk '$3 ~ /^\// {print $3}'); do \
      dpkg -S "$lib" 2>/dev/null || dpkg -S "$(realpath "$lib")" 2>/dev/null \
        || dpkg -S "/usr$lib" 2>/dev/null || dpkg -S "/usr$(realpath "$lib")"; \
    done | cut -d: -f1 | sort -u > runtime-packages \
 && echo fonts-dejavu-core >> runtime-packages && cat runtime-packages

FROM docker.io/library/debian:12

COPY --from=build /opt/lakewatch/runtime-packages /tmp/runtime-packages
RUN apt-get update -q \
 && DEBIAN_FRONTEND=noninteractive xargs -a /tmp/runtime-packages \
      apt-get install -y -q --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages
WORKDIR /opt/lakewatch
COPY --from=build /opt/lakewatch/build/lakewatch /opt/lakewatch/build/lakewatch
COPY --from=build /opt/lakewatch/web web
COPY --from=build /opt/lakewatch/maps maps
COPY --from=build /opt/lakewatch/policies policies

# The dashboard server. Inside a container it must listen beyond loopback, so it needs a
# token: mount one and point --token-file at it, e.g.
#   podman run -p 8080:8080 -p 8081:8081 -v $PWD/token:/run/lakewatch-token:ro \
#     -v lakewatch-data:/var/lib/lakewatch lakewatch
EXPOSE 8080 8081
VOLUME /var/lib/lakewatch
ENTRYPOINT ["/opt/lakewatch/build/lakewatch"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--ws-port", "8081", \
     "--data-dir", "/var/lib/lakewatch", "--token-file", "/run/lakewatch-token", \
     "--web-dir", "/opt/lakewatch/web"]
