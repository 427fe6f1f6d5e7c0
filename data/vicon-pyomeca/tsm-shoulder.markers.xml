<?xml version="1.0" encoding="UTF-8" ?>
<!-- Forearm and hand markers of the pyomeca recording (markers_analogs.c3d) on the thoracoscapular
     shoulder model (body tsm-shoulder), which has none: an OpenSim MarkerSet, added to the model
     by the ScaleTool settings tsm-shoulder.scale.xml (GenericModelMaker/marker_set_file), as
     OpenSim's ScaleTool adds one. This project's file (Apache-2.0 like the repository).
     A bony landmark, fixed: STYLr, the radial styloid, at the radius mesh's most distal vertex
     (its smallest y; models/tsm-shoulder/Geometry, CC BY 4.0), m in the radius' frame. With the
     epicondyles' centre it fixes elbow flexion and pronation in the static pose.
     The others, not fixed: placed from the static frame by the MarkerPlacer (their locations
     here only start it: LARM_elb at the ulna mesh's most proximal vertex, the olecranon; the
     hand is welded to the radius, so the hand's markers are on it). -->
<OpenSimDocument Version="40000">
	<MarkerSet name="pyomeca_forearm">
		<objects>
			<Marker name="LARM_elb">
				<socket_parent_frame>/bodyset/ulna</socket_parent_frame>
				<location>-0.0163 0.0121 -0.0014</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="STYLr">
				<socket_parent_frame>/bodyset/radius</socket_parent_frame>
				<location>0.041 -0.2433 0.0247</location>
				<fixed>true</fixed>
			</Marker>
			<Marker name="STYLr_up">
				<socket_parent_frame>/bodyset/radius</socket_parent_frame>
				<location>0.04 -0.22 0.03</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="WRIST">
				<socket_parent_frame>/bodyset/radius</socket_parent_frame>
				<location>0.0 -0.245 0.04</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="LARMm">
				<socket_parent_frame>/bodyset/radius</socket_parent_frame>
				<location>0.02 -0.12 0.03</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="LARM_ant">
				<socket_parent_frame>/bodyset/radius</socket_parent_frame>
				<location>0.04 -0.12 0.01</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="INDEX">
				<socket_parent_frame>/bodyset/hand</socket_parent_frame>
				<location>0.0 -0.1 0.0</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="LATH">
				<socket_parent_frame>/bodyset/hand</socket_parent_frame>
				<location>0.02 -0.06 0.02</location>
				<fixed>false</fixed>
			</Marker>
			<Marker name="LASTC">
				<socket_parent_frame>/bodyset/hand</socket_parent_frame>
				<location>-0.02 -0.06 0.0</location>
				<fixed>false</fixed>
			</Marker>
		</objects>
		<groups />
	</MarkerSet>
</OpenSimDocument>
