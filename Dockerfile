# netsim, installed exactly as the README installs it (pip install -e . in a venv).
FROM python:3.11-slim
WORKDIR /netsim
COPY . .
RUN python3 -m venv .venv && . .venv/bin/activate && pip install --no-cache-dir -e .
ENV PATH=/netsim/.venv/bin:$PATH \
    NETSIM_CACHE=/cache
ENTRYPOINT ["netsim"]
CMD ["--help"]
