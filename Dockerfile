# drake-flex on Python 3.12. Build and run (see README, "Docker"):
#   docker build -t drake-flex .
#   docker run --rm -v "$PWD/out:/out" drake-flex
# No Docker engine runs on our own machines: tests/test_install.py replays
# these steps (pip install . into a fresh Python 3.12 venv from a clean
# clone, then the default command from a folder outside the checkout).
FROM python:3.12-slim-bookworm

# Drake's wheel needs these shared libraries; graphviz draws diagram.svg/png;
# gcc builds the compiled loop's native library (without it runs use the
# casadi backend, which needs no compiler).
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
        libglib2.0-0 libx11-6 libsm6 graphviz gcc libc6-dev \
    && rm -rf /var/lib/apt/lists/*

ENV MPLBACKEND=Agg \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONDONTWRITEBYTECODE=1

# Install the package (not editable; the scenario files are package data).
COPY pyproject.toml README.md /tmp/drake-flex/
COPY drake_flex /tmp/drake-flex/drake_flex
RUN pip install /tmp/drake-flex && rm -rf /tmp/drake-flex

# Run as a non-root user; results go to the /out volume.
RUN useradd --create-home --uid 1000 flex \
    && mkdir /out && chown flex:flex /out
USER flex
WORKDIR /home/flex
VOLUME ["/out"]

# Meshcat (--meshcat) serves on the first free port from 7000 on.
EXPOSE 7000-7099

CMD ["drake-flex", "--plant", "flex2", "--ctrl", "dynamic", "--out", "/out"]
