#!/usr/bin/env python3
"""Prints the participant GUID prefix (first 6 bytes, hex) that DDS Security's PKI-DH gives a
participant holding each certificate: bit 0 set, then the first 47 bits of the SHA-256 of the
certificate's DER-encoded subject name (DDS Security 1.1, 9.3.3). The participant with the
smaller GUID begins the authentication handshake; a Cyclone DDS 0.10 station must be that one
against Fast DDS 2.9 (docs/ground-station.md). Usage: guid_prefix.py CERT.pem...
"""
import base64
import hashlib
import sys


def tlv(der, i):
    """Tag, start of content and length of the DER element at i."""
    tag, length = der[i], der[i + 1]
    i += 2
    if length & 0x80:
        n = length & 0x7F
        length = int.from_bytes(der[i:i + n], "big")
        i += n
    return tag, i, length


def children(der, start, length):
    out, i = [], start
    while i < start + length:
        tag, content, n = tlv(der, i)
        out.append((tag, i, content, n))
        i = content + n
    return out


def subject_der(pem_text):
    body = "".join(l for l in pem_text.splitlines() if l and "-----" not in l)
    der = base64.b64decode(body)
    _, content, length = tlv(der, 0)  # Certificate
    tbs = children(der, content, length)[0]
    fields = children(der, tbs[2], tbs[3])
    k = 1 if fields[0][0] == 0xA0 else 0  # optional [0] version
    subject = fields[k + 4]  # serial, signature, issuer, validity, subject
    return der[subject[1]:subject[2] + subject[3]]


def prefix(subject):
    bits = int.from_bytes(hashlib.sha256(subject).digest()[:6], "big") >> 1
    return (bits | 1 << 47).to_bytes(6, "big").hex()


def main(paths):
    if not paths:
        sys.exit("usage: guid_prefix.py CERT.pem...")
    for path in paths:
        try:
            with open(path, encoding="ascii") as f:
                print(prefix(subject_der(f.read())), path)
        except (OSError, ValueError, IndexError) as e:
            sys.exit(f"guid_prefix.py: error: {path}: not a readable PEM certificate ({e})")


if __name__ == "__main__":
    main(sys.argv[1:])
