# svg360 in a container, for Kubernetes (deploy/k8s/svg360-job.yaml) or any engine that runs
# images. Built from the repository root:  docker build -f deploy/Dockerfile -t svg360 .
# The build stage installs the build dependencies with the project's own script and makes a .deb
# (cpack); the runtime stage installs that .deb, so apt pulls in exactly the shared libraries
# dpkg-shlibdeps found, and runs as a non-root user.
# By default the image runs the web app (docs/serve.md) on port 8360 with its library in the
# /data volume; beyond the container's loopback it needs a token:
#   docker run -p 8360:8360 -v svg360-data:/data -e SVG360_TOKEN=some-long-secret svg360
# then open http://localhost:8360/?token=some-long-secret once. Other commands as arguments:
#   docker run -v "$PWD:/work" svg360 run in.svg -o out
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN bash scripts/install-deps.sh \
 && cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DSVG360_BUILD_TESTS=OFF \
 && cmake --build /build -j "$(nproc)" \
 && cd /build && cpack -G DEB -B /deb

FROM debian:12
COPY --from=build /deb/svg360_*.deb /tmp/
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends /tmp/svg360_*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/svg360_*.deb \
 && useradd --create-home --uid 10001 svg360 \
 && mkdir -p /data /work && chown 10001 /data /work
USER 10001
WORKDIR /work
VOLUME /data
EXPOSE 8360
ENTRYPOINT ["svg360"]
CMD ["serve", "--host", "0.0.0.0", "--port", "8360", "--data", "/data"]
