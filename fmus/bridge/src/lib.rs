//! The bridge modal subsystem FMU: thin glue exporting [`vbi_models::bridge::BridgeModel`].
vbi_fmi_export::export_fmi2!(vbi_models::bridge::BridgeModel);
vbi_models::export_source_id!();
