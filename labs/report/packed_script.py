"""A JavaScript file as a smaller script that inflates and runs it: the report's one copy
of meshcat's viewer script (0.85 MB, its largest file) in about a third of the bytes.

:func:`packed_script` writes the source deflated (raw DEFLATE, RFC 1951, zlib level 9),
in base64, behind a small synchronous inflater written here (stored, fixed and dynamic
Huffman blocks, decoded a bit at a time as RFC 1951 section 3.2 describes), which turns
it back into the very bytes of the source, decodes them as UTF-8 and runs them as an
inline ``<script>`` inserted where the loader runs: a script element inserted by the DOM
runs at once, in the global scope, as the ``<script src>`` it replaces would have. The
inflating is synchronous (the browser's ``DecompressionStream`` is not), so a page that
makes ``new MeshCat.Viewer`` in its next script needs no change, and the file opens from
``file://`` (no fetch). Measured in Chromium, each part timed inside the loader (five
fresh pages, load average 19 on 2 shared cores): base64 6-12 ms, inflating 37-64 ms,
UTF-8 1-12 ms, beside 310-760 ms for meshcat's script itself (parsed and run, the same
packed or not, load 16-20). A table-driven decoder (one lookup a symbol, tables of up to
2^15 entries per block) measured slower, 56-212 ms: its tables cost more than it saves;
the browser's DecompressionStream would save some 50 ms but is asynchronous, which the
view page's synchronous ``new MeshCat.Viewer`` does not allow.
"""

from __future__ import annotations

import base64
import zlib

#: the inflater (``%SIZE%``: the source's length in bytes; ``%DATA%``: its deflated
#: bytes in base64)
_LOADER = r"""/* meshcat's viewer script, deflated (RFC 1951) and base64: inflated and run
   below by dynlab's report (labs/report/packed_script.py). */
(function () {
  "use strict";
  var packed = "%DATA%";
  var raw = atob(packed), src = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) { src[i] = raw.charCodeAt(i); }
  var out = new Uint8Array(%SIZE%), pos = 0, at = 0, buffer = 0, count = 0;
  function bits(n) {
    while (count < n) {
      if (at >= src.length) { throw new Error("packed script: the data ends early"); }
      buffer |= src[at++] << count;
      count += 8;
    }
    var value = buffer & ((1 << n) - 1);
    buffer >>>= n;
    count -= n;
    return value;
  }
  // a canonical Huffman code from its code lengths: counts per length and the symbols
  // in code order (RFC 1951 3.2.2)
  function code(lengths) {
    var counts = new Uint16Array(16), offsets = new Uint16Array(16);
    var symbols = new Uint16Array(lengths.length), len, s;
    for (s = 0; s < lengths.length; s++) { counts[lengths[s]]++; }
    counts[0] = 0;
    for (len = 1; len < 15; len++) { offsets[len + 1] = offsets[len] + counts[len]; }
    for (s = 0; s < lengths.length; s++) {
      if (lengths[s]) { symbols[offsets[lengths[s]]++] = s; }
    }
    return { counts: counts, symbols: symbols };
  }
  function decode(h) {
    var value = 0, first = 0, index = 0, counts = h.counts;
    for (var len = 1; len < 16; len++) {
      if (count === 0) {  // the next byte (bits(1) inline: a call a bit was most of the time)
        if (at >= src.length) { throw new Error("packed script: the data ends early"); }
        buffer = src[at++];
        count = 8;
      }
      value |= buffer & 1;
      buffer >>>= 1;
      count--;
      var n = counts[len];
      if (value - first < n) { return h.symbols[index + value - first]; }
      index += n;
      first = (first + n) << 1;
      value <<= 1;
    }
    throw new Error("packed script: a code that is not in its table");
  }
  var LENGTH = [3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59,
    67, 83, 99, 115, 131, 163, 195, 227, 258];
  var LENGTH_BITS = [0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4,
    4, 5, 5, 5, 5, 0];
  var DISTANCE = [1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385,
    513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577];
  var DISTANCE_BITS = [0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9,
    10, 10, 11, 11, 12, 12, 13, 13];
  var ORDER = [16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15];
  function fixed() {
    var lengths = new Uint8Array(288), k;
    for (k = 0; k < 144; k++) { lengths[k] = 8; }
    for (; k < 256; k++) { lengths[k] = 9; }
    for (; k < 280; k++) { lengths[k] = 7; }
    for (; k < 288; k++) { lengths[k] = 8; }
    var distances = new Uint8Array(30);
    for (k = 0; k < 30; k++) { distances[k] = 5; }
    return [code(lengths), code(distances)];
  }
  function dynamic() {
    var nlen = bits(5) + 257, ndist = bits(5) + 1, ncode = bits(4) + 4, k;
    var lengths = new Uint8Array(19);
    for (k = 0; k < ncode; k++) { lengths[ORDER[k]] = bits(3); }
    var lencode = code(lengths), all = new Uint8Array(nlen + ndist);
    for (k = 0; k < nlen + ndist; ) {
      var symbol = decode(lencode), repeat, value = 0;
      if (symbol < 16) { all[k++] = symbol; continue; }
      if (symbol === 16) {
        if (k === 0) { throw new Error("packed script: a repeat with nothing before"); }
        value = all[k - 1];
        repeat = 3 + bits(2);
      } else if (symbol === 17) {
        repeat = 3 + bits(3);
      } else {
        repeat = 11 + bits(7);
      }
      if (k + repeat > nlen + ndist) { throw new Error("packed script: too many lengths"); }
      while (repeat--) { all[k++] = value; }
    }
    return [code(all.subarray(0, nlen)), code(all.subarray(nlen))];
  }
  var last = 0;
  while (!last) {
    last = bits(1);
    var type = bits(2);
    if (type === 0) {
      bits(count & 7);  // to the byte boundary
      var size = bits(16);
      if ((size ^ 0xffff) !== bits(16)) { throw new Error("packed script: bad block"); }
      while (size--) { out[pos++] = bits(8); }
      continue;
    }
    if (type === 3) { throw new Error("packed script: bad block type"); }
    var codes = type === 1 ? fixed() : dynamic();
    for (;;) {
      var symbol = decode(codes[0]);
      if (symbol < 256) { out[pos++] = symbol; continue; }
      if (symbol === 256) { break; }
      symbol -= 257;
      var length = LENGTH[symbol] + bits(LENGTH_BITS[symbol]);
      var d = decode(codes[1]);
      var distance = DISTANCE[d] + bits(DISTANCE_BITS[d]);
      if (distance > pos) { throw new Error("packed script: a distance too far back"); }
      while (length--) { out[pos] = out[pos - distance]; pos++; }
    }
  }
  if (pos !== out.length) { throw new Error("packed script: wrong length"); }
  var script = document.createElement("script");
  script.text = new TextDecoder("utf-8").decode(out);
  (document.head || document.documentElement).appendChild(script);
})();
"""


def deflated(source: bytes, level: int = 9) -> bytes:
    """``source`` as raw DEFLATE (no zlib header) at zlib's ``level`` (0: stored blocks)."""
    packer = zlib.compressobj(level, zlib.DEFLATED, -15)
    return packer.compress(source) + packer.flush()


def packed_script(source: bytes, level: int = 9) -> str:
    """The script that inflates ``source`` (a UTF-8 JavaScript file) and runs it."""
    data = base64.b64encode(deflated(source, level)).decode("ascii")
    return _LOADER.replace("%SIZE%", str(len(source))).replace("%DATA%", data)


def payload(script: str) -> bytes:
    """The source a :func:`packed_script` carries (to check it, in tests)."""
    start = script.index('var packed = "') + len('var packed = "')
    data = base64.b64decode(script[start : script.index('"', start)])
    return zlib.decompress(data, -15)
