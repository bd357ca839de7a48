# Lakewatch in a container: the same steps as on a fresh Debian 12 machine.
# (No Docker engine runs on the development machines; keep this a mirror of
# scripts/setup and the Makefile so that what CI tests is what the image runs.)
FROM debian:12

WORKDIR /opt/lakewatch
COPY scripts/setup scripts/setup
RUN scripts/setup && rm -rf /var/lib/apt/lists/*

COPY . .
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAKEWATCH_TESTS=OFF -DLAKEWATCH_BENCH=OFF \
      -DLAKEWATCH_MAPS_DIR=/opt/lakewatch/maps -DLAKEWATCH_POLICIES_DIR=/opt/lakewatch/policies \
 && cmake --build build -j "$(nproc)"

# The dashboard server. Inside a container it must listen beyond loopback, so it needs a
# token: mount one and point --token-file at it, e.g.
#   docker run -p 8080:8080 -p 8081:8081 -v $PWD/token:/run/lakewatch-token:ro \
#     -v lakewatch-data:/var/lib/lakewatch lakewatch
EXPOSE 8080 8081
VOLUME /var/lib/lakewatch
ENTRYPOINT ["/opt/lakewatch/build/lakewatch"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8080", "--ws-port", "8081", \
     "--data-dir", "/var/lib/lakewatch", "--token-file", "/run/lakewatch-token", \
     "--web-dir", "/opt/lakewatch/web"]
