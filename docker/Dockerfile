# dronegame on Debian 12, built with the same scripts the README and CI use, then installed with
# `cmake --install` into /opt/dronegame (a relocatable prefix: bin/, share/dronegame/).
#   docker build -f docker/Dockerfile -t dronegame .
#   docker compose -f docker/compose.yaml up     (a distributed run, one container per process)
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY . /src
# scripts/build.sh runs scripts/install-deps.sh (apt-get) and then CMake: the CI's own path.
RUN bash scripts/build.sh && cmake --install build --prefix /opt/dronegame && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/dronegame/bin:${PATH}
# `dronegame check configs/headon.yaml` etc. resolve against the installed configs.
WORKDIR /opt/dronegame/share/dronegame
CMD ["dronegame", "--help"]
