name: napari-geodesia
display_name: geodesia
visibility: public
categories: ["Segmentation", "Annotation", "IO"]
contributions:
  commands:
    - id: napari-geodesia.trace_widget
      python_name: napari_geodesia._tracing_widget:TracingWidget
      title: Trace vessels (geodesic minimal paths)
    - id: napari-geodesia.segment_widget
      python_name: napari_geodesia._segmentation_widget:SegmentationWidget
      title: Geodesic segmentation (distance map and Voronoi labels)
    - id: napari-geodesia.flatten_widget
      python_name: napari_geodesia._flatten_widget:FlattenWidget
      title: Flatten a surface (parameterization and checkerboard texture)
    - id: napari-geodesia.mesh_widget
      python_name: napari_geodesia._mesh_widget:MeshImageWidget
      title: Mesh an image (anisotropic geodesic triangles and their P1 approximation)
    - id: napari-geodesia.get_reader
      python_name: napari_geodesia._io:get_reader
      title: Open images and volumes with their spacing (geodesia.io)
    - id: napari-geodesia.get_swc_reader
      python_name: napari_geodesia._io:get_swc_reader
      title: Open SWC traces as editable Shapes and Points layers (physical units)
    - id: napari-geodesia.write_swc
      python_name: napari_geodesia._io:write_swc
      title: Save traces as SWC (physical units)
    - id: napari-geodesia.write_labels
      python_name: napari_geodesia._io:write_labels
      title: Save labels with their spacing
    - id: napari-geodesia.vessels_2d
      python_name: napari_geodesia._io:vessels_2d
      title: 2D vessel image
    - id: napari-geodesia.vessel_tree_3d
      python_name: napari_geodesia._io:vessel_tree_3d
      title: 3D synthetic vessel tree
  readers:
    - command: napari-geodesia.get_reader
      filename_patterns: ["*.nii", "*.nii.gz", "*.nrrd", "*.nhdr", "*.mha", "*.mhd", "*.dcm", "*.tif", "*.tiff"]
      accepts_directories: true
    - command: napari-geodesia.get_swc_reader
      filename_patterns: ["*.swc"]
      accepts_directories: false
  writers:
    - command: napari-geodesia.write_swc
      layer_types: ["shapes"]
      filename_extensions: [".swc"]
      display_name: SWC traces
    - command: napari-geodesia.write_labels
      layer_types: ["labels"]
      filename_extensions: [".nii.gz", ".nii", ".nrrd", ".mha", ".tif", ".tiff"]
      display_name: labels with spacing
  widgets:
    - command: napari-geodesia.trace_widget
      display_name: Trace vessels
    - command: napari-geodesia.segment_widget
      display_name: Geodesic segmentation
    - command: napari-geodesia.flatten_widget
      display_name: Flatten surface
    - command: napari-geodesia.mesh_widget
      display_name: Mesh image
  sample_data:
    - key: vessels2d
      display_name: Vessels (2D)
      command: napari-geodesia.vessels_2d
    - key: vessel_tree_3d
      display_name: Vessel tree (3D, 1.5 x 1 x 1 mm)
      command: napari-geodesia.vessel_tree_3d
