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
      operationId: getHealth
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
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [status, error, version]
                properties:
                  status: { type: string, enum: [unavailable] }
                  error: { type: string, description: "the database's error" }
                  version: { type: string }
  /v1/materials:
    post:
      operationId: createMaterial
      summary: Register a material (the JSON of a material file, schema_version 1)
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/Material" }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/CrossSite" }
        "201":
          description: Stored; the body has the id and the derived report
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MaterialCreated" }
          links:
            GetMaterial:
              operationId: getMaterial
              parameters: { id: "$response.body#/id" }
            GetMaterialGrading:
              operationId: getMaterialGrading
              parameters: { id: "$response.body#/id" }
            GetMaterialRestitution:
              operationId: getMaterialRestitution
              parameters: { id: "$response.body#/id" }
        "400": { $ref: "#/components/responses/Malformed" }
        "413": { $ref: "#/components/responses/Limit" }
        "422": { $ref: "#/components/responses/Invalid" }
    get:
      operationId: listMaterials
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
      operationId: getMaterial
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
  /v1/materials/{id}/grading.svg:
    get:
      operationId: getMaterialGrading
      summary: "Figure 2: the lab's grading and the numerical population of seed 1 at the test's fill mass"
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: "SVG: percent passing against sieve size (log axis), both curves, d10/d30/d60 marked"
          content:
            image/svg+xml:
              schema: { type: string }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/materials/{id}/restitution.svg:
    get:
      operationId: getMaterialRestitution
      summary: "Figure 5: box plot of the accepted restitution coefficients, rejected records listed"
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: SVG
          content:
            image/svg+xml:
              schema: { type: string }
        "404":
          description: No such material, or it has no restitution data
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/materials/{id}/shapes.svg:
    get:
      operationId: getMaterialShapes
      summary: "A Zingg diagram of the material's clump templates: S/I against I/L over Zingg's four classes and the published distribution the bundled stones are drawn from (Michikami et al. 2016, mean +- sd)"
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: SVG
          content:
            image/svg+xml:
              schema: { type: string }
        "404": { $ref: "#/components/responses/NotFound" }
  /v1/clumps:
    post:
      operationId: createClump
      summary: A clump of spheres from a grain's closed surface mesh, with its accuracy
      description: |
        The body is the mesh file (STL ASCII or binary, OBJ, PLY ASCII or binary), at most
        max_mesh_bytes (default 32 MiB) and max_mesh_triangles (default 500,000). The answer is
        the JSON `repose clump` prints: `spheres` as [x, y, z, r] in the mesh's frame and unit,
        and the report (settings, what reading mended, the mesh's exact properties, the clump's
        accuracy). Nothing is stored. One clump is made at a time; a request meanwhile is a 429.
      parameters:
        - { name: format, in: query, required: true, schema: { type: string, enum: [stl, obj, ply] } }
        - name: units
          in: query
          description: The mesh's length unit (every length of the answer is in it)
          schema: { type: string, enum: [mm, m], default: mm }
        - name: spheres
          in: query
          description: This many spheres (give this or volume_error)
          schema: { type: integer, minimum: 1, maximum: 200 }
        - name: volume_error
          in: query
          description: The fewest spheres whose volume misses the mesh's by at most this fraction
          schema: { type: number, exclusiveMinimum: true, minimum: 0, exclusiveMaximum: true, maximum: 1 }
        - name: selection
          in: query
          description: power-crust (the power crust's inner polar balls, each covering the most volume not yet covered; Amenta, Choi and Kolluri 2001), most-volume (the same greedy on the grid's maximal balls) or largest-first (CLUMP's rule)
          schema: { type: string, enum: [power-crust, most-volume, largest-first], default: power-crust }
        - name: resolution
          in: query
          description: Grid cubes along the mesh's longest edge
          schema: { type: integer, minimum: 8, maximum: 120, default: 80 }
      requestBody:
        required: true
        content:
          application/octet-stream:
            schema: { type: string, format: binary }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/CrossSite" }
        "200":
          description: The clump and its report
          content:
            application/json:
              schema: { $ref: "#/components/schemas/ClumpAnswer" }
        "400": { $ref: "#/components/responses/Malformed" }
        "413": { $ref: "#/components/responses/Limit" }
        "422":
          description: A setting out of range, a mesh that bounds no single solid (named), or too many triangles
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
        "429": { $ref: "#/components/responses/Limit" }
  /v1/jobs:
    post:
      operationId: createJob
      summary: Queue a sweep, a calibration or a pendulum campaign
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/JobRequest" }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/CrossSite" }
        "202":
          description: Queued
          content:
            application/json:
              schema: { $ref: "#/components/schemas/JobCreated" }
          links:
            GetJob:
              operationId: getJob
              parameters: { id: "$response.body#/id" }
            GetJobRuns:
              operationId: getJobRuns
              parameters: { id: "$response.body#/id" }
            GetJobSummary:
              operationId: getJobSummary
              parameters: { id: "$response.body#/id" }
            GetJobImpacts:
              operationId: getJobImpacts
              parameters: { id: "$response.body#/id" }
            GetJobAngles:
              operationId: getJobAngles
              parameters: { id: "$response.body#/id" }
            CancelJob:
              operationId: cancelJob
              parameters: { id: "$response.body#/id" }
        "400": { $ref: "#/components/responses/Malformed" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/Limit" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429": { $ref: "#/components/responses/Limit" }
    get:
      operationId: listJobs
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
      operationId: getJob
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
      operationId: getJobRuns
      summary: One row per stored simulation
      description: |
        friction_deg, seed, status, alpha1_1_deg..alpha1_8_deg, alpha2_1_deg..alpha2_8_deg,
        alpha1_mean_deg, alpha2_mean_deg, no_deposit, mass_on_plate_kg, spilled_mass_kg,
        wall_s, finished_at, error, engine (the engine fingerprint), repose_version, worker (the
        worker process that computed it). Empty cells where there is no value.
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
      operationId: getJobSummary
      summary: Per friction angle, box-plot statistics of alpha1 and alpha2
      description: |
        friction_deg, runs, deposit_runs, then for alpha1 and alpha2: n, min, q1, median, q3,
        max, mean, std [deg] over every direction of every run with a deposit; then a finished
        calibration's answer on every row: answer_friction_deg, answer_interval_low_deg,
        answer_interval_high_deg, identified, not_identified_because (empty otherwise).
        A pendulum job's instead: set (campaign, calibration: one per contact e, lab),
        contact_e, impacts, accepted, e_mean, e_std, e_median, e_min, e_max (e of the accepted
        impacts, energy balance), then its calibration's answer on every row:
        answer_contact_e, answer_interval_low, answer_interval_high, identified,
        not_identified_because.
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
  /v1/jobs/{id}/impacts.csv:
    get:
      operationId: getJobImpacts
      summary: A pendulum job's impacts, one row each (none until its campaign is stored)
      description: |
        impact, grain_a, grain_b (indices into the summary's pendulum.grains), m_a_kg, m_b_kg,
        v_a_before_x_m_s, v_b_before_x_m_s, v_a_after_x_m_s, v_b_after_x_m_s (along the line
        of impact), e_energy (empty when energy was gained), e_velocity, accepted,
        out_of_plane_deg, lever_arm_m, rotational_share (rotational energy after over the
        translational energy before), contacts, contact_duration_s.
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
        "404":
          description: No such job, or not a pendulum job
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/jobs/{id}/angles.svg:
    get:
      operationId: getJobAngles
      summary: "Figure 3: alpha1 and alpha2 per friction angle from the runs stored so far"
      description: |
        Box plots per friction angle, the lab's means dashed with their spread shaded; for a
        calibration the fits, the estimate with its interval and the identification flags of
        the runs so far. It grows while the job runs.
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: SVG
          content:
            image/svg+xml:
              schema: { type: string }
        "404":
          description: No such job, a pendulum job, or no run has left a deposit yet
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/jobs/{id}/runs/{run}/deposit.svg:
    get:
      operationId: getRunDeposit
      summary: A run's deposit from the side in the 8 directions, with what was measured on it
      description: |
        For each direction the profile the angles were read off (the silhouette by default;
        the measured flank dark, the opposite direction's mirrored light), the steepest
        fitted line whose slope is alpha1, and alpha2's triangle of height H over radius R;
        equal scales on both axes, lengths in mm. `run` is `<friction_deg>_<seed>` as in
        runs.csv, for example `30_2`.
      parameters:
        - $ref: "#/components/parameters/id"
        - name: run
          in: path
          required: true
          schema: { type: string, pattern: "^[0-9]+(\\.[0-9]+)?_[0-9]+$" }
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "400": { $ref: "#/components/responses/Malformed" }
        "200":
          description: SVG
          content:
            image/svg+xml:
              schema: { type: string }
        "404":
          description: >-
            No such job or run, a pendulum job, or nothing to draw: the run failed, left no
            deposit, or was stored by a build that did not keep its profiles
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /v1/workers:
    get:
      operationId: listWorkers
      summary: The live worker processes on the database (any host), oldest first
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "200":
          description: Workers whose registration has not expired
          content:
            application/json:
              schema: { $ref: "#/components/schemas/WorkerList" }
  /v1/jobs/{id}/cancel:
    post:
      operationId: cancelJob
      summary: Cancel a queued or running job (finished runs are kept)
      parameters:
        - $ref: "#/components/parameters/id"
      responses:
        "405": { $ref: "#/components/responses/MethodNotAllowed" }
        "500": { $ref: "#/components/responses/Internal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "403": { $ref: "#/components/responses/CrossSite" }
        "202":
          description: Cancelled (its simulations stop within a heartbeat, 2 s at most)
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
      schema: { type: integer, minimum: 0, maximum: 9223372036854775807, default: 0 }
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
    CrossSite:
      description: A browser's request from another site's page (its Origin, or Sec-Fetch-Site), refused with or without a token (field origin)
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
      description: A limit that protects the host (413 body size, 422 runs, spheres or triangles, 429 queue or clump slot)
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
  schemas:
    Vector3: { type: array, items: { type: number }, minItems: 3, maxItems: 3 }
    ClumpAnswer:
      type: object
      additionalProperties: false
      required: [spheres, report]
      properties:
        spheres:
          description: "[x, y, z, r] per sphere, in the mesh's frame and unit"
          type: array
          items: { type: array, items: { type: number }, minItems: 4, maxItems: 4 }
        report:
          type: object
          additionalProperties: false
          required: [settings, notes, mesh, accuracy]
          properties:
            settings:
              type: object
              additionalProperties: false
              required: [format, units, target, selection, resolution, max_triangles]
              properties:
                format: { type: string, enum: [stl, obj, ply] }
                units: { type: string, enum: [mm, m] }
                target:
                  description: "{spheres: N} or {volume_error: E}"
                  type: object
                  additionalProperties: false
                  minProperties: 1
                  maxProperties: 1
                  properties:
                    spheres: { type: integer }
                    volume_error: { type: number }
                selection: { type: string, enum: [power-crust, most-volume, largest-first] }
                resolution: { type: integer }
                max_triangles: { type: integer }
            notes: { description: "What reading mended (a mesh turned inside out), in words", type: array, items: { type: string } }
            mesh:
              description: The mesh as a solid, lengths in its unit L; exact (divergence theorem)
              type: object
              additionalProperties: false
              required: [triangles, vertices, volume, centroid, inertia, principal_moments, principal_axes,
                         equivalent_diameter, sieve_size, dimensions, elongation, flatness]
              properties:
                triangles: { type: integer }
                vertices: { type: integer }
                volume: { type: number, description: "[L^3]" }
                centroid: { $ref: "#/components/schemas/Vector3" }
                inertia: { description: "About the centroid per unit density [L^5]", type: array, items: { $ref: "#/components/schemas/Vector3" } }
                principal_moments: { $ref: "#/components/schemas/Vector3" }
                principal_axes: { description: "Unit vectors, the columns in the moments' order", type: array, items: { $ref: "#/components/schemas/Vector3" } }
                equivalent_diameter: { type: number }
                sieve_size: { type: number }
                dimensions: { $ref: "#/components/schemas/Vector3" }
                elongation: { type: number }
                flatness: { type: number }
            accuracy:
              type: object
              additionalProperties: false
              required: [spheres, volume_error, principal_moment_errors, surface_deviation_mean,
                         surface_deviation_max, dice, grid_cells]
              properties:
                spheres: { type: integer }
                volume_error: { type: number, description: "(V_clump - V_mesh) / V_mesh" }
                principal_moment_errors: { $ref: "#/components/schemas/Vector3" }
                surface_deviation_mean: { type: number, description: "Over the equivalent diameter" }
                surface_deviation_max: { type: number }
                dice: { type: number }
                grid_cells: { type: integer }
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
        limit: { type: string, enum: [max_body_bytes, max_runs_per_job, max_spheres_per_run, max_queued_jobs, max_mesh_bytes, max_mesh_triangles, max_concurrent_clumps, max_pendulum_impacts] }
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
        kind: { type: string, enum: [sweep, calibration, pendulum] }
        friction_deg:
          description: "sweep: the friction angles [deg], a list; pendulum: the contact friction angle [deg], a number in [0, 90), default 30"
          oneOf:
            - { type: array, items: { type: number } }
            - { type: number }
        replicates: { type: integer, minimum: 1, maximum: 4294967295, default: 3, description: "runs per angle: a sweep runs seeds 1..=n at every angle; a calibration gives every run a seed of its own (angle by angle, each step after the last)" }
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
          description: "calibration only: angles added by each adaptive step (alias refine_points), each with replicates runs of new seeds"
        target_interval_deg:
          type: number
          minimum: 0
          exclusiveMinimum: true
          default: 2
          description: "calibration only: stop once the interval is narrower [deg]"
        max_runs:
          type: integer
          minimum: 0
          maximum: 4294967295
          description: "calibration only: run budget; default 15 x replicates, capped by max_runs_per_job"
        fidelity: { $ref: "#/components/schemas/Fidelity" }
        impacts: { type: integer, minimum: 1, maximum: 10000, default: 400, description: "pendulum only: impacts of the campaign, and as many at each calibrate_e; impacts x (1 + calibrate_e) is bounded by max_pendulum_impacts" }
        seed: { type: integer, minimum: 0, maximum: 18446744073709551615, default: 1, description: "pendulum only: seed of the grains drawn and their orientations" }
        restitution: { type: number, minimum: 0, exclusiveMinimum: true, maximum: 1, default: 0.9, description: "pendulum only: the contact law's coefficient of restitution [-]" }
        string_length_m: { type: number, minimum: 0, exclusiveMinimum: true, maximum: 10, default: 0.5, description: "pendulum only: pivot to centre of mass [m]" }
        release_deg: { type: number, minimum: 0, exclusiveMinimum: true, maximum: 60, default: 15, description: "pendulum only: A's string from the vertical at release [deg]" }
        start_deg: { type: number, minimum: 0, exclusiveMinimum: true, default: 1, description: "pendulum only: where A's simulation starts on its swing [deg], at most release_deg" }
        time_step_fraction: { type: number, minimum: 0, exclusiveMinimum: true, maximum: 1, default: 0.025, description: "pendulum only: time step as a fraction of the engine's stable limit" }
        max_out_of_plane_deg: { type: number, minimum: 0, maximum: 90, default: 5, description: "pendulum only: the plane condition [deg]" }
        max_spin_share: { type: number, minimum: 0, maximum: 1, default: 0.02, description: "pendulum only: the central-impact condition, the largest share of the approach's energy carried away as rotation [-]" }
        calibrate_e:
          type: array
          minItems: 2
          maxItems: 20
          items: { type: number, minimum: 0, exclusiveMinimum: true, maximum: 1 }
          description: "pendulum only: also calibrate the contact e against the material's accepted pendulum records (2 or more needed), impacts at each of these contact e, ascending"
    WorkerList:
      type: object
      additionalProperties: false
      required: [workers]
      properties:
        workers:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [name, engine, threads, started_at, expires_at]
            properties:
              name: { type: string, description: "<host>-pid<N>-<hex>, as its logs and the runs name it" }
              engine: { type: string, description: engine fingerprint of its build; it takes only jobs pinned to it }
              threads: { type: integer }
              started_at: { type: string }
              expires_at: { type: string, description: "when its registration lapses unless renewed (every third of its lease)" }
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
        report: { $ref: "#/components/schemas/MaterialReport" }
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
        material: { $ref: "#/components/schemas/Material" }
        report: { $ref: "#/components/schemas/MaterialReport" }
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
        kind: { type: string, enum: [sweep, calibration, pendulum] }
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
        kind: { type: string, enum: [sweep, calibration, pendulum] }
        status: { $ref: "#/components/schemas/Status" }
        request:
          nullable: true
          description: "the request with every default filled in (null if it cannot be read)"
          anyOf: [{ $ref: "#/components/schemas/ResolvedJobRequest" }]
        error: { type: string, nullable: true }
        cancel_requested: { type: boolean }
        created_at: { type: string }
        started_at: { type: string, nullable: true }
        finished_at: { type: string, nullable: true }
        worker:
          type: string
          nullable: true
          description: The worker process that took the job's last design step, as its logs name it (runs.csv names each run's)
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
                required: [friction_deg, seed, phase, simulated_s, worker]
                properties:
                  friction_deg: { type: number }
                  seed: { type: integer }
                  phase: { type: string, enum: [starting, fill, lift, rest, pendulum], description: "a deposit test's phase; pendulum: a pendulum job's campaign (no finer progress)" }
                  simulated_s: { type: number, description: "simulated time in the phase [s], as of the run's last heartbeat" }
                  worker: { type: string, description: the worker process simulating it }
            eta_s: { type: number, nullable: true }
        summary:
          nullable: true
          description: "When succeeded: what the runs add up to (null before)"
          anyOf: [{ $ref: "#/components/schemas/JobSummary" }]
        links:
          type: object
          additionalProperties: false
          required: [self, runs_csv, summary_csv, cancel]
          properties:
            self: { type: string }
            runs_csv: { type: string }
            summary_csv: { type: string }
            impacts_csv: { type: string, description: pendulum jobs only }
            cancel: { type: string }
    Material:
      type: object
      additionalProperties: false
      description: |
        A material definition (the guide, docs/src/materials.md). Lengths of sieves and of the test in mm,
        angles in degrees, the rest SI. Every bound here is checked by the server too, with
        the rest of the materials check's rules (grading increasing, templates connected, ...): a 422
        lists every problem with its JSON path.
      required: [schema_version, name, density_kg_m3, youngs_pa, poisson, grading, clumps]
      properties:
        schema_version: { type: integer, enum: [1] }
        name: { type: string }
        note: { type: string, description: "free text, for example where the data come from" }
        density_kg_m3: { type: number, minimum: 0, exclusiveMinimum: true, description: "solid density of the grains [kg/m^3]" }
        youngs_pa: { type: number, minimum: 0, exclusiveMinimum: true, description: "Young's modulus of the grains [Pa]" }
        poisson: { type: number, minimum: -1, maximum: 0.5, exclusiveMinimum: true, exclusiveMaximum: true, description: "Poisson's ratio of the grains [-]" }
        wall:
          type: object
          additionalProperties: false
          description: The test's walls (cylinder and plate)
          properties:
            youngs_pa: { type: number, minimum: 0, exclusiveMinimum: true, default: 2.1e11, description: "[Pa]" }
            poisson: { type: number, minimum: -1, maximum: 0.5, exclusiveMinimum: true, exclusiveMaximum: true, default: 0.3 }
            friction_deg: { type: number, minimum: 0, maximum: 90, exclusiveMaximum: true, default: 20, description: "grain-wall friction angle [deg]" }
            plate_friction_deg: { type: number, minimum: 0, maximum: 90, exclusiveMaximum: true, description: "grain-plate friction angle [deg] (the surface the deposit forms on); default friction_deg" }
        grading:
          type: array
          minItems: 2
          description: "sieves, sizes increasing, cumulative passing nondecreasing"
          items:
            type: object
            additionalProperties: false
            required: [size_mm, passing_pct]
            properties:
              size_mm: { type: number, minimum: 0.01, maximum: 1000, description: "square aperture [mm]" }
              passing_pct: { type: number, minimum: 0, maximum: 100, description: "cumulative percent passing by mass [%]" }
        clumps:
          type: array
          minItems: 1
          maxItems: 1000
          items:
            type: object
            additionalProperties: false
            required: [name, spheres]
            properties:
              name: { type: string }
              spheres:
                type: array
                minItems: 1
                maxItems: 256
                description: "[x, y, z, r] in any consistent unit; scaled to size by the grading"
                items: { type: array, items: { type: number }, minItems: 4, maxItems: 4 }
              weight: { type: number, minimum: 0, exclusiveMinimum: true, description: "share of grains of this shape by number; default 1" }
              source_volume: { type: number, minimum: 0, exclusiveMinimum: true, description: "volume of the solid (mesh) the clump was made from, in the spheres' unit cubed; the check reports the clump's volume error against it" }
        deposit:
          type: array
          description: "the lab's cylinder-lift tests, one entry per test"
          items:
            type: object
            additionalProperties: false
            required: [alpha1_deg, alpha2_deg]
            properties:
              alpha1_deg: { type: array, items: { type: number }, description: "steepest slope per direction [deg]" }
              alpha2_deg: { type: array, items: { type: number }, description: "atan(height / radius) per direction [deg]" }
        restitution:
          type: object
          additionalProperties: false
          properties:
            pendulum:
              type: array
              description: "double-pendulum impacts: A strikes B; velocities along the line of impact"
              items:
                type: object
                additionalProperties: false
                required: [m_a_kg, m_b_kg, v_a_before_m_s, v_b_before_m_s, v_a_after_m_s, v_b_after_m_s]
                properties:
                  m_a_kg: { type: number }
                  m_b_kg: { type: number }
                  v_a_before_m_s: { type: number }
                  v_b_before_m_s: { type: number }
                  v_a_after_m_s: { type: number }
                  v_b_after_m_s: { type: number }
            values: { type: array, items: { type: number }, description: "coefficients measured by other means [-]" }
            contact_e: { type: number, minimum: 0, maximum: 1, exclusiveMinimum: true, description: "the contact law's e the deposit tests simulate with, calibrated to the pendulum (`repose pendulum --calibrate-e`, a pendulum job's calibration) [-]; without it the mean of the accepted records and values" }
        test:
          type: object
          additionalProperties: false
          description: The cylinder-lift test and the friction range to search
          properties:
            cylinder_diameter_mm: { type: number, default: 144, description: "inner diameter [mm]" }
            plate_diameter_mm: { type: number, default: 206, description: "larger than the cylinder's [mm]" }
            fill_mass_kg: { type: number, minimum: 0, maximum: 1000, exclusiveMinimum: true, default: 8, description: "[kg]" }
            friction_range_deg:
              type: array
              items: { type: number, minimum: 0, maximum: 90, exclusiveMinimum: true, exclusiveMaximum: true }
              minItems: 2
              maxItems: 2
              default: [10, 45]
              description: "[low, high] contact friction angles to search [deg]"
            alpha1_window_mm: { type: number, minimum: 0, exclusiveMinimum: true, description: "the lab's protocol for alpha1: the length of flank, along the plate, its steepest line is fitted over [mm], at most the plate's radius; applied alike to simulated deposits; default 4 d50" }
    BoxStats:
      type: object
      additionalProperties: false
      description: "n, mean, sample standard deviation, median, quartiles (numpy's linear rule), min, max; in the unit of the quantity"
      required: [n, mean, std, median, q1, q3, min, max]
      properties:
        n: { type: integer }
        mean: { type: number }
        std: { type: number }
        median: { type: number }
        q1: { type: number }
        q3: { type: number }
        min: { type: number }
        max: { type: number }
    MaterialReport:
      type: object
      additionalProperties: false
      description: The derived grading, restitution and deposit statistics, and each template's size figures
      required: [valid, errors, name, grading, restitution, contact_restitution, deposit, templates]
      properties:
        valid: { type: boolean }
        errors:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [path, message]
            properties:
              path: { type: string }
              message: { type: string }
        name: { type: string, nullable: true }
        grading:
          type: object
          nullable: true
          additionalProperties: false
          required: [d10_mm, d30_mm, d50_mm, d60_mm, cu, cc, uscs, gradation]
          properties:
            d10_mm: { type: number }
            d30_mm: { type: number }
            d50_mm: { type: number }
            d60_mm: { type: number }
            cu: { type: number, description: "uniformity coefficient d60 / d10" }
            cc: { type: number, description: "coefficient of curvature d30^2 / (d10 d60)" }
            uscs: { type: string, enum: [GW, GP, SW, SP] }
            gradation: { type: string }
        restitution:
          type: object
          nullable: true
          additionalProperties: false
          required: [records, summary]
          properties:
            records:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [e_energy, e_velocity, momentum_imbalance, accepted, flags]
                properties:
                  e_energy: { type: number, nullable: true, description: "from the energy balance (Eqs. 3-4); null when energy was gained" }
                  e_velocity: { type: number }
                  momentum_imbalance: { type: number, description: "|p_before - p_after| / |p_before|" }
                  accepted: { type: boolean }
                  flags: { type: array, items: { type: string }, description: "why a record was rejected" }
            summary:
              nullable: true
              description: "the accepted coefficients"
              anyOf: [{ $ref: "#/components/schemas/BoxStats" }]
        contact_restitution:
          nullable: true
          anyOf: [{ $ref: "#/components/schemas/ContactRestitution" }]
        deposit:
          type: object
          nullable: true
          additionalProperties: false
          required: [alpha1_deg, alpha2_deg]
          properties:
            alpha1_deg: { nullable: true, anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
            alpha2_deg: { nullable: true, anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
        templates:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [name, spheres, volume_per_sieve_size_cubed, equivalent_diameter_per_sieve_size, volume_error_estimate, elongation, flatness, sphericity]
            properties:
              name: { type: string }
              spheres: { type: integer }
              volume_per_sieve_size_cubed: { type: number }
              equivalent_diameter_per_sieve_size: { type: number }
              volume_error_estimate: { type: number }
              elongation: { type: number, description: "I/L of the union of the template's spheres (principal dimensions L >= I >= S)" }
              flatness: { type: number, description: S/I }
              sphericity: { type: number, description: "Sneed and Folk's maximum projection sphericity (S^2/(L I))^(1/3)" }
              volume_error: { type: number, description: "the clump's volume against its source solid's, V_clump / V_source - 1 (when the template gives source_volume)" }
    ContactRestitution:
      type: object
      additionalProperties: false
      description: "The contact law's e the simulations use, and its source: the material's calibrated restitution.contact_e, the mean of its accepted records and values (the paper's practice), or 0.9 without any"
      required: [e, source]
      properties:
        e: { type: number, description: "[-]" }
        source: { type: string, enum: [calibrated, lab_mean, default] }
    ResolvedJobRequest:
      type: object
      additionalProperties: false
      description: A job request as the server read it, every default filled in (the material id aside)
      required: [kind, replicates, fidelity]
      properties:
        kind: { type: string, enum: [sweep, calibration, pendulum] }
        replicates: { type: integer }
        friction_deg: { type: array, items: { type: number } }
        objective: { type: string, enum: [alpha1, alpha2, combined] }
        friction_range_deg: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        design_points: { type: integer }
        step_points: { type: integer }
        target_interval_deg: { type: number }
        max_runs: { type: integer }
        impacts: { type: integer }
        seed: { type: integer }
        restitution: { type: number }
        string_length_m: { type: number }
        release_deg: { type: number }
        start_deg: { type: number }
        time_step_fraction: { type: number }
        max_out_of_plane_deg: { type: number }
        max_spin_share: { type: number }
        calibrate_e: { type: array, items: { type: number } }
        fidelity:
          description: "a pendulum job's is the defaults, unused (its grains are at full stiffness; replicates is 1: one campaign)"
          allOf: [{ $ref: "#/components/schemas/Fidelity" }]
          required: [stiffness_scale, time_step_fraction, fill_mass_fraction, lift_speed_m_s,
            rest_speed_m_s, spheres_per_clump, sleep_speed_m_s, fill_candidates]
    FrictionSummary:
      type: object
      additionalProperties: false
      required: [friction_deg, runs, deposit_runs, alpha1_deg, alpha2_deg]
      properties:
        friction_deg: { type: number }
        runs: { type: integer }
        deposit_runs: { type: integer, description: "runs that left a deposit" }
        alpha1_deg: { nullable: true, description: "every direction of every run with a deposit [deg]", anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
        alpha2_deg: { nullable: true, anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
    JobSummary:
      type: object
      additionalProperties: false
      required: [kind, runs, no_deposit_runs, frictions, calibration, design, engine, restitution, superseded_runs]
      properties:
        kind: { type: string, enum: [sweep, calibration, pendulum] }
        runs: { type: integer }
        no_deposit_runs: { type: integer }
        frictions:
          type: array
          description: "per friction angle, ascending: box-plot statistics of alpha1 and alpha2 (paper Figure 3)"
          items: { $ref: "#/components/schemas/FrictionSummary" }
        calibration: { nullable: true, description: "calibrations only", anyOf: [{ $ref: "#/components/schemas/Calibration" }] }
        design:
          type: object
          nullable: true
          description: "calibrations only: the angles run, and why the design stopped"
          additionalProperties: false
          required: [settings, runs_used, steps, stop, stop_text]
          properties:
            settings:
              type: object
              additionalProperties: false
              required: [design_points, step_points, replicates, target_interval_deg, max_runs]
              properties:
                design_points: { type: integer }
                step_points: { type: integer }
                replicates: { type: integer }
                target_interval_deg: { type: number }
                max_runs: { type: integer }
            runs_used: { type: integer }
            steps:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [friction_deg, seeds]
                properties:
                  friction_deg: { type: array, items: { type: number } }
                  seeds: { type: array, items: { type: integer }, minItems: 2, maxItems: 2, description: "first and last seed of the step" }
                  replicates: { type: integer, description: "each angle's own seeds, angle i from seeds[0] + i x replicates; absent: every angle ran every seed (a design stored before calibrations gave each run its own seed)" }
            stop: { type: string, enum: [target_width, budget, unreachable, lab_limited] }
            stop_text: { type: string }
        engine: { type: string, nullable: true, description: "fingerprint of the engine that computed every run" }
        restitution:
          nullable: true
          description: "the contact law's e every run of a sweep or calibration used, and its source; null for a pendulum job (its setup gives its contact e)"
          anyOf: [{ $ref: "#/components/schemas/ContactRestitution" }]
        superseded_runs: { type: integer, description: "runs of another engine found at the start and recomputed" }
        pendulum: { $ref: "#/components/schemas/PendulumSummary" }
    PendulumSummary:
      type: object
      additionalProperties: false
      description: "pendulum jobs only: the campaign as `repose pendulum` prints it, its impacts counted (their rows are impacts.csv), and the calibration of the contact e when asked"
      required: [setup, seed, grains, impacts, accepted_impacts, simulated, lab, calibration]
      properties:
        setup:
          type: object
          additionalProperties: false
          required: [string_length_m, release_deg, start_deg, restitution, friction_deg, time_step_fraction, quiet_after_s, max_out_of_plane_deg, max_spin_share]
          properties:
            string_length_m: { type: number }
            release_deg: { type: number }
            start_deg: { type: number }
            restitution: { type: number }
            friction_deg: { type: number }
            time_step_fraction: { type: number }
            quiet_after_s: { type: number }
            max_out_of_plane_deg: { type: number }
            max_spin_share: { type: number }
        seed: { type: integer }
        grains:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [template, size_mm, mass_kg]
            properties:
              template: { type: integer }
              size_mm: { type: number }
              mass_kg: { type: number }
        impacts: { type: integer }
        accepted_impacts: { type: integer, description: "impacts the lab's filters, the plane and the central-impact conditions accept" }
        simulated: { nullable: true, description: "e of the accepted impacts (energy balance)", anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
        lab: { nullable: true, description: "the material's accepted records", anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
        calibration:
          type: object
          nullable: true
          additionalProperties: false
          required: [lab_mean, lab_mean_se, lab_records, points, reachable, contact_e, interval, identified, reasons]
          properties:
            lab_mean: { type: number }
            lab_mean_se: { type: number }
            lab_records: { type: integer }
            points:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [contact_e, impacts, accepted]
                properties:
                  contact_e: { type: number }
                  impacts: { type: integer }
                  accepted: { nullable: true, anyOf: [{ $ref: "#/components/schemas/BoxStats" }] }
            reachable: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
            contact_e: { type: number }
            interval: { type: array, nullable: true, items: { type: number }, minItems: 2, maxItems: 2 }
            identified: { type: boolean }
            reasons: { type: array, items: { type: string } }
    Calibration:
      type: object
      additionalProperties: false
      description: The answer of a calibration (the guide, docs/src/calibration.md)
      required: [objective, friction_deg, interval_deg, identified, reasons, estimates, fit, points, lab, interval]
      properties:
        objective: { type: string, enum: [alpha1, alpha2, combined] }
        friction_deg: { type: number, description: "the chosen objective's estimate [deg]" }
        interval_deg: { $ref: "#/components/schemas/AnswerInterval" }
        identified: { type: boolean }
        reasons: { type: array, items: { type: string }, description: "why not identified, one sentence per failed check" }
        estimates:
          type: object
          additionalProperties: false
          required: [alpha1, alpha2, combined]
          properties:
            alpha1: { $ref: "#/components/schemas/Estimate" }
            alpha2: { $ref: "#/components/schemas/Estimate" }
            combined: { $ref: "#/components/schemas/Estimate" }
        fit:
          type: object
          additionalProperties: false
          required: [degree, dof, alpha1, alpha2, local_span_deg, local_alpha1, local_alpha2]
          properties:
            degree: { type: integer }
            dof: { type: integer, description: "runs minus coefficients" }
            alpha1: { $ref: "#/components/schemas/Curve" }
            alpha2: { $ref: "#/components/schemas/Curve" }
            local_span_deg: { $ref: "#/components/schemas/Interval" }
            local_alpha1: { $ref: "#/components/schemas/Curve" }
            local_alpha2: { $ref: "#/components/schemas/Curve" }
        points:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [friction_deg, deposit_runs, alpha1_mean_deg, alpha2_mean_deg]
            properties:
              friction_deg: { type: number }
              deposit_runs: { type: integer }
              alpha1_mean_deg: { type: number }
              alpha2_mean_deg: { type: number }
        lab:
          type: object
          additionalProperties: false
          required: [alpha1_mean_deg, alpha1_scale_deg, alpha2_mean_deg, alpha2_scale_deg, tests, observations]
          properties:
            alpha1_mean_deg: { type: number }
            alpha1_scale_deg: { type: number }
            alpha2_mean_deg: { type: number }
            alpha2_scale_deg: { type: number }
            tests: { type: integer }
            observations: { type: integer }
        interval:
          type: object
          additionalProperties: false
          required: [method, confidence, seeds, lab_tests, lab_variance_share, dof, forecast, note]
          properties:
            method: { type: string, enum: [inversion, none] }
            confidence: { type: number }
            seeds: { type: integer }
            lab_tests: { type: integer }
            lab_variance_share:
              type: number
              nullable: true
              description: "at the estimate, the lab mean's share of the variance of the objective's statistic [-]; the rest is the simulations'"
            dof:
              type: integer
              nullable: true
              description: "degrees of freedom of the inversion's t quantile: the local fit's residual ones plus the lab's tests less one [-]"
            forecast:
              type: object
              nullable: true
              additionalProperties: false
              description: what more runs or more lab tests could do to the interval, read at the estimate
              required: [runs_could_narrow_by, more_lab_tests, width_with_more_lab_tests_deg]
              properties:
                runs_could_narrow_by:
                  type: number
                  description: "the most that runs, however many, could narrow the interval by [-]: 1 - (z / t) sqrt(lab share); the design stops as lab_limited under 0.3"
                more_lab_tests: { type: integer }
                width_with_more_lab_tests_deg:
                  type: number
                  description: "about the interval's width with that many more lab tests [deg]"
            note: { type: string }
    Interval:
      type: array
      items: { type: number }
      minItems: 2
      maxItems: 2
      description: "[low, high] friction angle [deg]"
    AnswerInterval:
      type: array
      nullable: true
      items: { type: number }
      minItems: 2
      maxItems: 2
      description: "identified: the 95% interval [low, high] of the friction angle [deg]; NOT identified: the lowest and highest angle of the range consistent with the lab, or null when no angle is"
    Curve:
      description: "a fitted alpha(phi) [deg against deg]: a polynomial (the whole-range fit, and a local fit over fewer than 4 angles), or a curve that levels off (the local fit), by `shape`"
      oneOf:
        - type: object
          additionalProperties: false
          required: [shape, coefficients, residual_sd_deg]
          properties:
            shape: { type: string, enum: [polynomial] }
            coefficients: { type: array, items: { type: number }, description: "c0 + c1 phi + ..., phi in deg, constant first" }
            residual_sd_deg: { $ref: "#/components/schemas/ResidualSd" }
        - type: object
          additionalProperties: false
          required: [shape, start_deg, width_deg, c0_deg, c1_deg, kappa, residual_sd_deg]
          properties:
            shape: { type: string, enum: [saturating] }
            start_deg: { type: number, description: "the lowest fitted friction angle [deg]" }
            width_deg: { type: number, description: "the fitted angles' span [deg]" }
            c0_deg: { type: number, description: "alpha at start_deg [deg]; alpha = c0 + c1 (1 - exp(-kappa u)) / kappa, u = (phi - start_deg) / width_deg" }
            c1_deg: { type: number, description: "the slope at start_deg times width_deg [deg]" }
            kappa: { type: number, description: "the fall of the log-slope across width_deg [-]; 0 is a straight line" }
            residual_sd_deg: { $ref: "#/components/schemas/ResidualSd" }
    ResidualSd:
      type: number
      nullable: true
      description: "a run's mean angle about the fit [deg]; null without residual degrees of freedom"
    Estimate:
      type: object
      additionalProperties: false
      required: [friction_deg, interval_deg, at_bound, fitted_alpha1_deg, fitted_alpha2_deg, discrepancy, identification]
      properties:
        friction_deg: { type: number }
        interval_deg: { $ref: "#/components/schemas/AnswerInterval" }
        at_bound: { type: boolean, description: "the minimum lies on an end of the range" }
        fitted_alpha1_deg: { type: number }
        fitted_alpha2_deg: { type: number }
        discrepancy: { type: number, description: "the objective's value (Eq. 1) [-]" }
        identification:
          type: object
          additionalProperties: false
          required: [identified, target_reached, misfit_sd, flat_response, alpha1, alpha2, reasons]
          properties:
            identified: { type: boolean }
            target_reached: { type: boolean }
            misfit_sd: { type: number }
            flat_response: { type: boolean }
            alpha1: { $ref: "#/components/schemas/AngleCheck" }
            alpha2: { $ref: "#/components/schemas/AngleCheck" }
            reasons: { type: array, items: { type: string } }
    AngleCheck:
      type: object
      additionalProperties: false
      required: [lab_mean_deg, fitted_deg, reachable_deg, reach_gap_deg, target_reached, reach_gap_se_deg,
        misfit_sd, slope_deg_per_deg, slope_se_deg_per_deg, flat_response]
      properties:
        lab_mean_deg: { type: number }
        fitted_deg: { type: number }
        reachable_deg: { $ref: "#/components/schemas/Interval" }
        reach_gap_deg: { type: number, description: "how far the lab's mean lies outside reachable_deg [deg], 0 inside" }
        target_reached: { type: boolean, description: "reach_gap_deg is 0 or at most 2 standard errors of the fitted extreme (REACH_SE)" }
        reach_gap_se_deg: { type: number, nullable: true }
        misfit_sd: { type: number, description: "|fitted - lab mean| over the lab's standard deviation [-]" }
        slope_deg_per_deg: { type: number }
        slope_se_deg_per_deg: { type: number, nullable: true }
        flat_response: { type: boolean }
