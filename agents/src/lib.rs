//! # throwlab-agents: the throwing model, the SQP, and the learners
//!
//! What a learner is made of (SPEC §9–10); what runs, measures and ranks learners lives
//! in the crate `throwlab-eval`, which knows them only through [`learner::Learner`] and
//! the registry [`learners::Registry`] (one entry per learner, [`learners::registry`]).
//!
//! | concern | module |
//! |---|---|
//! | the paper's throwing model, generic over dual numbers (SPEC §9, paper eq. 1–16) | [`model`] |
//! | the dense SQP solver whose QP subproblems go to Clarabel | [`nlp`] |
//! | the inverse problem of the paper's learner, eq. 19, and its benchmark instances | [`inverse`] |
//! | the [`learner::Learner`] trait (propose and learn) | [`learner`] |
//! | one file per learner, their registry entries and the public registry (SPEC §10) | [`learners`], [`learners::builtin`], [`learners::registry`] |

pub mod inverse;
pub mod learner;
pub mod learners;
pub mod model;
pub mod nlp;
