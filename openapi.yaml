openapi: 3.0.3
info:
  title: repose calibration service
  version: 0.1.0
  description: |
    Submit a material, queue a sweep or a calibration of its contact friction angle against
    the cylinder-lift deposit test (Zarattini & Gabrieli, Eq. 1), poll, download CSV.
    Every 4xx body is JSON with `error` (message) and `field` (the JSON path or parameter at
    fault, null when none is); 422s add `errors` (every problem); limit errors add `limit`,
    `max` and `requested`.
servers:
  - url: http://127.0.0.1:8080
# A server started with --api-token (REPOSE_API_TOKEN) needs `Authorization: Bearer <token>` on
# every route but /health; one started without needs nothing.
security:
  - {}
  - bearerAuth: []
paths:
  /health:
    get:
      summary: Liveness and database check
      security: []
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "200":
          description: Healthy
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Health" }
        "503":
          description: The database does not answer
  /v1/materials:
    post:
      summary: Register a material (the JSON of a material file, schema_version 1)
      requestBody:
        required: true
        content:
          application/json:
            schema: { type: object, description: "see README, Materials" }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "201":
          description: Stored; the body has the id and the derived report
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MaterialCreated" }
        "400": { $ref: "#/components/responses/Malformed" }
        "413": { $ref: "#/components/responses/Limit" }
        "422": { $ref: "#/components/responses/Invalid" }
    get:
      summary: List materials, oldest first
      parameters:
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/offset"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: A page of materials
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MaterialList" }
        "400": { $ref: "#/components/responses/Malformed" }
        "422":
          description: A query value out of range, or an unknown status
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/materials/{id}:
    get:
      summary: A material with its derived grading, restitution and deposit statistics
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: The definition and its report
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MaterialView" }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/jobs:
    post:
      summary: Queue a sweep or a calibration
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/JobRequest" }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "202":
          description: Queued
          content:
            application/json:
              schema: { $ref: "#/components/schemas/JobCreated" }
        "400": { $ref: "#/components/responses/Malformed" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/Limit" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429": { $ref: "#/components/responses/Limit" }
    get:
      summary: List jobs in submission order
      parameters:
        - name: status
          in: query
          schema: { $ref: "#/components/schemas/Status" }
        - $ref: "#/components/parameters/limit"
        - $ref: "#/components/parameters/offset"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: A page of jobs
          content:
            application/json:
              schema: { $ref: "#/components/schemas/JobList" }
        "400": { $ref: "#/components/responses/Malformed" }
        "422":
          description: A query value out of range, or an unknown status
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/jobs/{id}:
    get:
      summary: Status, progress, timestamps, error, and the summary when done
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: The job
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Job" }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/jobs/{id}/runs.csv:
    get:
      summary: One row per stored simulation
      description: |
        friction_deg, seed, status, alpha1_1_deg..alpha1_8_deg, alpha2_1_deg..alpha2_8_deg,
        alpha1_mean_deg, alpha2_mean_deg, no_deposit, mass_on_plate_kg, spilled_mass_kg,
        wall_s, finished_at, error, engine (the engine fingerprint), repose_version. Empty cells
        where there is no value.
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: CSV
          content:
            text/csv:
              schema: { type: string }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/jobs/{id}/summary.csv:
    get:
      summary: Per friction angle, box-plot statistics of alpha1 and alpha2
      description: |
        friction_deg, runs, deposit_runs, then for alpha1 and alpha2: n, min, q1, median, q3,
        max, mean, std [deg] over every direction of every run with a deposit; then a finished
        calibration's answer on every row: answer_friction_deg, answer_interval_low_deg,
        answer_interval_high_deg, identified, not_identified_because (empty otherwise).
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: CSV
          content:
            text/csv:
              schema: { type: string }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/jobs/{id}/cancel:
    post:
      summary: Cancel a queued or running job (finished runs are kept)
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "202":
          description: Cancelled, or cancelling (a running simulation stops within a second)
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Job" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The job is already finished
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: The server's --api-token, compared in constant time
  parameters:
    id:
      name: id
      in: path
      required: true
      schema: { type: string }
    limit:
      name: limit
      in: query
      schema: { type: integer, minimum: 1, maximum: 1000, default: 50 }
    offset:
      name: offset
      in: query
      schema: { type: integer, minimum: 0, default: 0 }
  responses:
    MethodNotAllowed:
      description: The path exists but not with this method
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Internal:
      description: Something the client cannot fix (a database failure is logged, not detailed)
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Unauthorized:
      description: The server has an API token and the request does not carry it (field authorization)
      headers:
        WWW-Authenticate:
          schema: { type: string, example: Bearer }
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Malformed:
      description: Malformed JSON or an unreadable query parameter
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Invalid:
      description: Readable but invalid; every problem with its JSON path
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    NotFound:
      description: No such material, job or route
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Limit:
      description: A limit that protects the host (413 body size, 422 runs or spheres, 429 queue)
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
  schemas:
    Status:
      type: string
      enum: [queued, running, succeeded, failed, cancelled]
    Error:
      type: object
      additionalProperties: false
      required: [error, field]
      properties:
        error: { type: string }
        field: { type: string, nullable: true }
        errors:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [field, message]
            properties:
              field: { type: string }
              message: { type: string }
        limit: { type: string, enum: [max_body_bytes, max_runs_per_job, max_spheres_per_run, max_queued_jobs] }
        max: { type: integer }
        requested: { type: integer, nullable: true }
    Fidelity:
      type: object
      additionalProperties: false
      description: Scene knobs; missing ones take the defaults
      properties:
        stiffness_scale: { type: number, description: "factor on Young's modulus [-]" }
        time_step_fraction: { type: number, description: "fraction of the critical step, (0, 1]" }
        fill_mass_fraction: { type: number, description: "share of the test's fill mass, (0, 1]" }
        lift_speed_m_s: { type: number, description: "[m/s]" }
        rest_speed_m_s: { type: number, description: "[m/s]" }
        spheres_per_clump:
          type: integer
          nullable: true
          minimum: 1
          description: "at most this many spheres per clump (templates reduced, volume kept); null: as defined"
        sleep_speed_m_s:
          type: number
          nullable: true
          description: "freeze grains calm below this speed until a force imbalance wakes them [m/s], at most rest_speed_m_s; null: no freezing"
        fill_candidates:
          type: integer
          minimum: 1
          maximum: 4096
          description: "candidate places tried per grain by the fill, the lowest kept [-]"
    JobRequest:
      type: object
      additionalProperties: false
      required: [material_id, kind]
      properties:
        material_id: { type: string }
        kind: { type: string, enum: [sweep, calibration] }
        friction_deg:
          type: array
          items: { type: number }
          description: "sweep only: friction angles [deg]"
        replicates: { type: integer, minimum: 1, default: 3, description: "seeds 1..=n at every angle" }
        objective: { type: string, enum: [alpha1, alpha2, combined], default: combined }
        friction_range_deg:
          type: array
          items: { type: number }
          minItems: 2
          maxItems: 2
          description: "calibration only; default the material's test.friction_range_deg"
        design_points: { type: integer, minimum: 2, maximum: 50, default: 5 }
        step_points:
          type: integer
          minimum: 0
          maximum: 10
          default: 2
          description: "calibration only: angles added by each adaptive step (alias refine_points), each run with replicates new seeds"
        target_interval_deg:
          type: number
          minimum: 0
          exclusiveMinimum: true
          default: 2
          description: "calibration only: stop once the interval is narrower [deg]"
        max_runs:
          type: integer
          description: "calibration only: run budget; default 15 x replicates, capped by max_runs_per_job"
        fidelity: { $ref: "#/components/schemas/Fidelity" }
    Health:
      type: object
      additionalProperties: false
      required: [status, version]
      properties:
        status: { type: string, example: ok }
        version: { type: string }
    MaterialCreated:
      type: object
      additionalProperties: false
      required: [id, name, url, created_at, report]
      properties:
        id: { type: string }
        name: { type: string }
        url: { type: string }
        created_at: { type: string }
        report: { type: object, description: "the derived grading, restitution and deposit statistics" }
    MaterialListItem:
      type: object
      additionalProperties: false
      required: [id, name, created_at]
      properties:
        id: { type: string }
        name: { type: string }
        created_at: { type: string }
    MaterialList:
      type: object
      additionalProperties: false
      required: [materials, total, limit, offset]
      properties:
        materials: { type: array, items: { $ref: "#/components/schemas/MaterialListItem" } }
        total: { type: integer }
        limit: { type: integer }
        offset: { type: integer }
    MaterialView:
      type: object
      additionalProperties: false
      required: [id, name, created_at, material, report]
      properties:
        id: { type: string }
        name: { type: string }
        created_at: { type: string }
        material: { type: object, description: "the material as registered (README, Materials)" }
        report: { type: object, description: "the derived grading, restitution and deposit statistics" }
    JobCreated:
      type: object
      additionalProperties: false
      required: [id, status, status_url, runs_total]
      properties:
        id: { type: string }
        status: { type: string, example: queued }
        status_url: { type: string }
        runs_total: { type: integer }
    JobListItem:
      type: object
      additionalProperties: false
      required: [id, material_id, kind, status, runs_done, runs_total, created_at, finished_at,
        status_url]
      properties:
        id: { type: string }
        material_id: { type: string }
        kind: { type: string, enum: [sweep, calibration] }
        status: { $ref: "#/components/schemas/Status" }
        runs_done: { type: integer }
        runs_total: { type: integer }
        created_at: { type: string }
        finished_at: { type: string, nullable: true }
        status_url: { type: string }
    JobList:
      type: object
      additionalProperties: false
      required: [jobs, total, limit, offset]
      properties:
        jobs: { type: array, items: { $ref: "#/components/schemas/JobListItem" } }
        total: { type: integer }
        limit: { type: integer }
        offset: { type: integer }
    Job:
      type: object
      additionalProperties: false
      required: [id, material_id, kind, status, request, error, cancel_requested, created_at,
        started_at, finished_at, worker, progress, summary, links]
      properties:
        id: { type: string }
        material_id: { type: string }
        kind: { type: string, enum: [sweep, calibration] }
        status: { $ref: "#/components/schemas/Status" }
        request: { type: object, nullable: true, description: "the request with every default filled in" }
        error: { type: string, nullable: true }
        cancel_requested: { type: boolean }
        created_at: { type: string }
        started_at: { type: string, nullable: true }
        finished_at: { type: string, nullable: true }
        worker:
          type: string
          nullable: true
          description: The worker process that claimed the job last (its lease), as its logs name it
        progress:
          type: object
          additionalProperties: false
          required: [runs_done, runs_total, runs_failed, running, eta_s]
          properties:
            runs_done: { type: integer }
            runs_total: { type: integer }
            runs_failed: { type: integer }
            running:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [friction_deg, seed, phase, simulated_s]
                properties:
                  friction_deg: { type: number }
                  seed: { type: integer }
                  phase: { type: string, enum: [starting, fill, lift, rest] }
                  simulated_s: { type: number }
            eta_s: { type: number, nullable: true }
        summary:
          type: object
          nullable: true
          description: |
            When succeeded: per friction angle the box-plot statistics of alpha1 and alpha2
            (n, mean, std, median, q1, q3, min, max [deg]); for calibrations the chosen
            friction_deg with interval_deg, and the estimate of each objective.
        links:
          type: object
          additionalProperties: false
          required: [self, runs_csv, summary_csv, cancel]
          properties:
            self: { type: string }
            runs_csv: { type: string }
            summary_csv: { type: string }
            cancel: { type: string }
