# One image for both services of docker-compose.yml: the console and the controller emulator.
FROM python:3.11-slim

RUN apt-get update \
    && apt-get install -y --no-install-recommends nodejs npm \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /app
COPY pyproject.toml requirements.lock README.md ./
COPY sim sim
COPY server server
COPY hardware_bridge hardware_bridge
COPY web web
# editable, so the console finds web/ (and its node_modules) next to its own package
RUN pip install --no-cache-dir -c requirements.lock -e . \
    && cd web && npm ci --no-audit --no-fund

EXPOSE 8000 7001
CMD ["spar", "serve", "--host", "0.0.0.0", "--port", "8000"]
