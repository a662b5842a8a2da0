//! Put a correction to work: corrected paths and programs, frame export for every controller.
