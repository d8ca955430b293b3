# The service's OpenAPI 3.1 document. openapi.py reads it once and fills in, per server:
#   ${version} ${algorithm}        the core's (ppj.__version__, ppj.ALGORITHM, the default algorithm)
#   ${algorithms} ${max_dimensions}  ppj.ALGORITHMS, ppj.MAX_DIMENSIONS
#   ${algorithm_list} ${algorithm_descriptions}  every name of ppj.ALGORITHMS as text, alone or described (names.py)
#   ${max_count}                   this server's limit (PPJ_MAX_COUNT)
#   ${index_space} ${max_seed}     ppj.INDEX_SPACE, ppj.MAX_SEED
#   ${dtypes} ${formats}           ppj.DTYPES, the service's formats (encoders.FORMATS)
# A value that is a marker alone becomes that value (a number, a list); a marker inside text is written into it.
# The 429 answer of GET /v1/samples is added by openapi.py when the server limits the request rate, and the explorer's
# paths (/, /explorer.js, /explorer.css) from explorer.py.
openapi: 3.1.0
info:
  title: ppj
  version: ${version}
  summary: Progressive 2D sample sequences (${algorithm_list}; ${algorithm} by default) by count and seed.
  description: >-
    Every sequence is a pure function of (algorithm, seed, index), so responses never change: they carry a strong
    ETag and are cacheable for a year. Errors are RFC 9457 problem details.
  license:
    name: see the project's license

paths:
  /v1/samples:
    get:
      operationId: getSamples
      summary: A window of a sample sequence (${algorithm_list})
      description: >-
        Rows [offset, offset + count) of the sequence of `seed` of `algorithm`, shape (count, 2), as (x, y) in
        [0, 1)^2 (or raw uint32); with `dimensions` D, shape (count, D, 2): D decorrelated pairs per sample, pair 0
        the plain sequence. Formats: json (numbers that parse back exactly; `samples` nested as the array), npy (the
        .npy format), bin (little-endian rows in C order, 8 bytes per pair, 16 for float64), csv (a header `x,y`, or
        `x0,y0,x1,y1,...` with dimensions, then one line per sample). Unknown query parameters are refused.
      parameters: &sample-parameters
        - name: count
          in: query
          required: true
          description: >-
            Number of samples, 0..${max_count} (this server's limit); with dimensions, count x dimensions must be at
            most ${max_count}.
          schema: {type: integer, minimum: 0, maximum: "${max_count}"}
        - name: seed
          in: query
          required: false
          description: Any unsigned 64-bit integer.
          schema: {type: integer, minimum: 0, maximum: "${max_seed}", default: 0}
        - name: offset
          in: query
          required: false
          description: Index of the first sample; offset + count must be at most ${index_space}.
          schema: {type: integer, minimum: 0, maximum: "${index_space}", default: 0}
        - name: dtype
          in: query
          required: false
          description: >-
            uint32: the raw fixed-point coordinates u; float64: u * 2^-32 (exact); float32: (u >> 8) * 2^-24 (exact,
            never 1.0).
          schema: {type: string, enum: "${dtypes}", default: float32}
        - name: algorithm
          in: query
          required: false
          description: >-
            The sequence. ${algorithm_descriptions}.
          schema: {type: string, enum: "${algorithms}", default: "${algorithm}"}
        - name: dimensions
          in: query
          required: false
          description: >-
            Pairs per sample, 1..${max_dimensions}: the answer's shape is (count, dimensions, 2), pair 0 the plain
            sequence and each other pair decorrelated from it (for sobol-1, each domain of two pairs from the
            others; an odd last pair is a 2D domain). Absent: shape (count, 2).
          schema: {type: integer, minimum: 1, maximum: "${max_dimensions}"}
        - name: format
          in: query
          required: false
          description: >-
            Body format. When absent, the Accept header chooses (application/json, application/x-npy,
            application/octet-stream, text/csv), and json when it does not say.
          schema: {type: string, enum: "${formats}"}
        - name: If-None-Match
          in: header
          required: false
          description: Entity tags (or *) of a copy the client holds; a match answers 304.
          schema: {type: string}
      responses:
        "200":
          description: The samples.
          headers: &cache-headers
            ETag:
              description: >-
                Strong tag naming the algorithm and every parameter, e.g. "${algorithm}-s7-o0-c16-float32-json", or
                "pmj02-1-s7-o0-c16-d4-float32-json" with algorithm=pmj02-1&dimensions=4 (sobol-1's tags differ from
                pmj02-1's even where the samples are the same).
              schema: {type: string}
            Cache-Control:
              description: "public, max-age=31536000, immutable: a sequence never changes."
              schema: {type: string}
            Vary:
              description: Accept, when `format` was not given and the Accept header chose it.
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/SampleSet"}
            application/x-npy:
              schema: {type: string, format: binary}
            application/octet-stream:
              schema: {type: string, format: binary}
            text/csv:
              schema: {type: string}
        "304":
          description: "If-None-Match matched: the client's copy is current."
          headers: *cache-headers
        "400":
          description: A parameter is missing, malformed, out of range, repeated or unknown.
          content: &problem {application/problem+json: {schema: {$ref: "#/components/schemas/Problem"}}}
        "406":
          description: "`format` absent and the Accept header matches no format."
          content: *problem
        "503":
          description: No backend could generate the samples, or too many connections.
          content: *problem
    head:
      operationId: headSamples
      summary: Headers of GET /v1/samples, no body
      description: >-
        The same headers as GET, with Content-Length. For bin and npy they follow from the parameters alone, so
        nothing is generated.
      parameters: *sample-parameters
      responses:
        "200":
          description: Headers only.
          headers: *cache-headers
        "304":
          description: If-None-Match matched.
          headers: *cache-headers
        "400":
          description: Bad parameter (no body).
        "406":
          description: No acceptable format (no body).
        "503":
          description: No backend could generate (no body).

  /v1/frames:
    get:
      operationId: getFrame
      summary: A frame's samples, every pixel's (a tile of it, or all)
      description: >-
        Pixel (x, y) of a width x height frame gets spp samples of the one sequence `seed` of `algorithm`, at a block
        of indices chosen by a keyed scramble of its Morton index, so the error of neighbouring pixels is spread as
        blue noise (the same numbers as ppj.generate_frame). The answer is the tile [x0, x0 + w) x [y0, y0 + h), shape
        (h, w, spp, 2), or (h, w, spp, dimensions, 2); a tile is the crop of the whole frame. Formats: json (the
        parameters, then `samples` nested as the array), npy, bin (the array's little-endian bytes in C order), csv
        (a header `px,py,s,x,y`, or `px,py,s,x0,y0,x1,y1,...` with dimensions, then one line per sample: pixels in C
        order, row y0 first, x from x0 to x0 + w - 1 along it, then the pixel's samples s = 0..spp-1). w x h x spp
        x max(1, dimensions) must be at most ${max_count}, and 4^ceil(log2 max(width, height)) x spp rounded up to
        a power of two at most ${index_space}. Unknown query parameters are refused.
      parameters: &frame-parameters
        - name: width
          in: query
          required: true
          description: The frame's width in pixels, 1..65536.
          schema: {type: integer, minimum: 1, maximum: 65536}
        - name: height
          in: query
          required: true
          description: The frame's height in pixels, 1..65536.
          schema: {type: integer, minimum: 1, maximum: 65536}
        - name: spp
          in: query
          required: true
          description: >-
            Samples per pixel, 0..${max_count}; w x h x spp x max(1, dimensions) must be at most ${max_count}.
          schema: {type: integer, minimum: 0, maximum: "${max_count}"}
        - name: seed
          in: query
          required: false
          description: The frame's sequence, any unsigned 64-bit integer.
          schema: {type: integer, minimum: 0, maximum: "${max_seed}", default: 0}
        - name: x0
          in: query
          required: false
          description: The tile's first column, 0..width-1.
          schema: {type: integer, minimum: 0, maximum: 65535, default: 0}
        - name: y0
          in: query
          required: false
          description: The tile's first row, 0..height-1.
          schema: {type: integer, minimum: 0, maximum: 65535, default: 0}
        - name: w
          in: query
          required: false
          description: The tile's width, 1..width-x0 (absent, width-x0).
          schema: {type: integer, minimum: 1, maximum: 65536}
        - name: h
          in: query
          required: false
          description: The tile's height, 1..height-y0 (absent, height-y0).
          schema: {type: integer, minimum: 1, maximum: 65536}
        - name: dtype
          in: query
          required: false
          description: As for /v1/samples.
          schema: {type: string, enum: "${dtypes}", default: float32}
        - name: algorithm
          in: query
          required: false
          description: >-
            The sequence, pmj02-1 by default (its frames are stratified along each axis too). ${algorithm_descriptions}.
          schema: {type: string, enum: "${algorithms}", default: pmj02-1}
        - name: dimensions
          in: query
          required: false
          description: >-
            Pairs per sample, 1..${max_dimensions}, each taking the pixel's index through its own padding as in
            /v1/samples. Absent: shape (h, w, spp, 2).
          schema: {type: integer, minimum: 1, maximum: "${max_dimensions}"}
        - name: format
          in: query
          required: false
          description: Body format; when absent, the Accept header chooses, as for /v1/samples.
          schema: {type: string, enum: "${formats}"}
        - name: If-None-Match
          in: header
          required: false
          description: Entity tags (or *) of a copy the client holds; a match answers 304.
          schema: {type: string}
      responses:
        "200":
          description: The tile's samples.
          headers: &frame-headers
            ETag:
              description: >-
                Strong tag naming the algorithm and every parameter, e.g.
                "frame-pmj02-1-s7-64x32-spp4-t0.0.64.32-float32-json" (t: x0.y0.w.h; -d4 with dimensions=4).
              schema: {type: string}
            Cache-Control:
              description: "public, max-age=31536000, immutable: a frame never changes."
              schema: {type: string}
            Vary:
              description: Accept, when `format` was not given and the Accept header chose it.
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Frame"}
            application/x-npy:
              schema: {type: string, format: binary}
            application/octet-stream:
              schema: {type: string, format: binary}
            text/csv:
              schema: {type: string}
        "304":
          description: "If-None-Match matched: the client's copy is current."
          headers: *frame-headers
        "400":
          description: >-
            A parameter is missing, malformed, out of range, repeated or unknown; the tile leaves the frame; the
            frame is beyond this server's limit or the index space.
          content: *problem
        "406":
          description: "`format` absent and the Accept header matches no format."
          content: *problem
        "503":
          description: No backend could generate the samples, or too many connections.
          content: *problem
    head:
      operationId: headFrame
      summary: Headers of GET /v1/frames, no body
      description: >-
        The same headers as GET, with Content-Length. For bin and npy they follow from the parameters alone, so
        nothing is generated.
      parameters: *frame-parameters
      responses:
        "200":
          description: Headers only.
          headers: *frame-headers
        "304":
          description: If-None-Match matched.
          headers: *frame-headers
        "400":
          description: Bad parameter (no body).
        "406":
          description: No acceptable format (no body).
        "503":
          description: No backend could generate (no body).

  /healthz:
    get:
      operationId: getHealth
      summary: Liveness
      responses:
        "200":
          description: The server answers.
          content:
            application/json:
              schema: {type: object, required: [status], properties: {status: {const: ok}}}

  /v1/info:
    get:
      operationId: getInfo
      summary: Version, algorithms, backend and device, limits, cache figures
      responses:
        "200":
          description: About this server.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Info"}

  /metrics:
    get:
      operationId: getMetrics
      summary: Counters in the Prometheus text format
      responses:
        "200":
          description: Prometheus text exposition format 0.0.4.
          content:
            text/plain:
              schema: {type: string}

  /openapi.json:
    get:
      operationId: getOpenApi
      summary: This document
      responses:
        "200":
          description: OK
          content:
            application/json:
              schema: {type: object}

  /docs:
    get:
      operationId: getDocs
      summary: This document as a page
      responses:
        "200":
          description: HTML.
          content:
            text/html:
              schema: {type: string}
        "304":
          description: "If-None-Match matched: the client's copy is current."

components:
  schemas:
    SampleSet:
      type: object
      required: [algorithm, seed, offset, count, dtype, samples]
      additionalProperties: false
      properties:
        algorithm: {type: string, enum: "${algorithms}"}
        seed: {type: integer, minimum: 0, maximum: "${max_seed}"}
        offset: {type: integer, minimum: 0, maximum: "${index_space}"}
        count: {type: integer, minimum: 0, maximum: "${max_count}"}
        dtype: {type: string, enum: "${dtypes}"}
        dimensions:
          description: Present when the request gave it; then every sample is a list of that many pairs.
          type: integer
          minimum: 1
          maximum: "${max_dimensions}"
        samples:
          type: array
          maxItems: "${max_count}"
          items:
            oneOf:
              - $ref: "#/components/schemas/Pair"
              - type: array
                minItems: 1
                maxItems: "${max_dimensions}"
                items: {$ref: "#/components/schemas/Pair"}
    Frame:
      type: object
      required: [algorithm, seed, width, height, spp, tile, dtype, samples]
      additionalProperties: false
      properties:
        algorithm: {type: string, enum: "${algorithms}"}
        seed: {type: integer, minimum: 0, maximum: "${max_seed}"}
        width: {type: integer, minimum: 1, maximum: 65536}
        height: {type: integer, minimum: 1, maximum: 65536}
        spp: {type: integer, minimum: 0, maximum: "${max_count}"}
        tile:
          description: The tile answered, [x0, y0, w, h].
          type: array
          minItems: 4
          maxItems: 4
          items: {type: integer, minimum: 0, maximum: 65536}
        dimensions:
          description: Present when the request gave it; then every sample is a list of that many pairs.
          type: integer
          minimum: 1
          maximum: "${max_dimensions}"
        dtype: {type: string, enum: "${dtypes}"}
        samples:
          description: Rows (h), pixels (w), samples (spp), then a pair, or a list of dimensions pairs.
          type: array
          items: {type: array, items: {type: array}}
    Pair:
      type: array
      minItems: 2
      maxItems: 2
      # A coordinate: at most the largest uint32 (the raw dtype).
      items: {type: number, minimum: 0, maximum: 4294967295}
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string, format: uri-reference}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        instance: {type: string, format: uri-reference}
        parameter: {type: string, description: The parameter at fault.}
        allowed: {type: string, description: What the parameter may be.}
    Info:
      type: object
      required: [service, version, algorithm, algorithms, backend, backends, limits, cache]
      properties:
        service: {const: ppj}
        version: {type: string}
        algorithm: {type: string, description: The default algorithm (a request without `algorithm`).}
        algorithms: {type: array, items: {type: string, enum: "${algorithms}"}, description: Every algorithm served.}
        backend: {type: object, required: [requested]}
        backends: {type: array, items: {type: object, required: [name, available]}}
        limits: {type: object, required: [max_count, max_dimensions, index_space, cache_bytes]}
        cache:
          type: object
          required: [hits, misses, evictions, bytes, entries]
          additionalProperties: {type: integer, minimum: 0}
