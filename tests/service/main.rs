//! The service's tests, one file per concern, in one test binary: they share one build of what
//! the service links (tokio, sqlx, axum), which a binary per file compiled ten times over.
//! Every test that touches the store runs on both backends (`sqlite::<test>`,
//! `postgres::<test>`: `common::on_both_backends`).

#[path = "../common/mod.rs"]
mod common;

mod api;
mod bounds;
mod clumps;
mod engine_fingerprint;
mod openapi_contract;
mod page;
mod pendulum;
mod queue;
mod restart;
mod run_threads;
mod twin;
mod workers;
