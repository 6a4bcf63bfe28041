//! The vehicle (train) FMU: thin glue exporting [`vbi_models::train::TrainModel`].
vbi_fmi_export::export_fmi2!(vbi_models::train::TrainModel);
vbi_models::export_source_id!();
