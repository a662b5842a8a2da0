//! placeholder
#![allow(missing_docs)]
use super::{Applied, Correction, SyntaxError};
pub fn apply(_s: &[u8], _c: &Correction) -> Result<Applied, SyntaxError> {
    todo!()
}
