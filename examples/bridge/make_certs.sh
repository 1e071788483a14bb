#!/usr/bin/env bash
# Makes a test CA, a bridge certificate (for localhost and 127.0.0.1) and a client certificate
# (common name given, default alice) with openssl, for tls_bridge.json5 / tls_client.json5.
# usage: examples/bridge/make_certs.sh DIR [CLIENT_CN]
# For production use your organisation's CA; keep the private keys private.
set -euo pipefail
dir="${1:?usage: make_certs.sh DIR [CLIENT_CN]}"
cn="${2:-alice}"
# Private keys are readable by their owner only: made under umask 077, checked below.
umask 077
mkdir -p "$dir"
cd "$dir"
openssl req -x509 -newkey rsa:2048 -nodes -keyout ca-key.pem -out ca.pem -days 365 \
    -subj "/CN=gsa test CA" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null
leaf() { # name cn san
    openssl req -newkey rsa:2048 -nodes -keyout "$1-key.pem" -out "$1.csr" -subj "/CN=$2" 2>/dev/null
    printf 'basicConstraints=CA:FALSE\nkeyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth,clientAuth\nsubjectAltName=%s\n' "$3" > "$1.ext"
    openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca-key.pem -CAcreateserial -out "$1-cert.pem" \
        -days 365 -extfile "$1.ext" 2>/dev/null
    rm -f "$1.csr" "$1.ext"
}
leaf bridge localhost "DNS:localhost,IP:127.0.0.1"
leaf client "$cn" "DNS:$cn"
chmod 600 ./*-key.pem
chmod 644 ./ca.pem ./*-cert.pem
echo "wrote $dir/{ca,bridge-cert,bridge-key,client-cert,client-key}.pem"
