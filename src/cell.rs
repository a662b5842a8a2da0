//! The cell file: robot model, tool, driver and wiring of one robot cell.
