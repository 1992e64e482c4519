/*******************************************************************************
 * parsedrape.cpp
 *
 * Drape: the drape { } block.  The block's grammar is libdrape's (one
 * grammar for .drape files and scenes); here POV-Ray's parser serves it as
 * a drape_reader: the next token, and numbers, vectors and strings read by
 * POV-Ray itself, so they may be expressions, identifiers, macro results
 * or depend on clock.  Errors are reported at the token they name.
 *
 * POV-Ray's own errors (a malformed expression) are exceptions; they
 * must not cross the plug-in's C code, so the reader catches them, tells
 * the grammar to stop, and the exception is thrown again here, as POV-Ray
 * would have thrown it.
 *
 * Only "drape" is a reserved word: the words inside the block are
 * recognised by the grammar alone, so scenes using them as identifiers
 * still parse.
 *
 * ---------------------------------------------------------------------------
 * Part of povray-drape, a patched POV-Ray 3.7 (AGPL-3.0-or-later, like
 * POV-Ray itself).
 * SPDX-License-Identifier: AGPL-3.0-or-later
 *******************************************************************************/

#include <ctype.h>
#include <stdio.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include <exception>
#include <map>

// frame.h must always be the first POV file included (pulls in platform config)
#include "backend/frame.h"
#include "backend/parser/parse.h"
#include "backend/scene/scene.h"
#include "backend/scene/drape.h"

#include "drape.h"
#include "pov_mem.h"

// this must be the last file included
#include "base/povdebug.h"

namespace pov
{

/// POV-Ray's parser as a drape_reader (drape.h).
struct DrapeReader
{
	Parser& parser;
	std::vector<DrapeSourcePos>& positions; ///< of each token peeked
	std::exception_ptr failure;             ///< POV-Ray's own error
	TOKEN peeked;

	DrapeReader(Parser& p, std::vector<DrapeSourcePos>& pos) : parser(p), positions(pos), peeked(END_OF_FILE_TOKEN) {}

	drape_reader Interface()
	{
		drape_reader r = { this, Peek, Skip, Number, Vector, String };
		return r;
	}

	static DrapeSourcePos Here(const Parser& p)
	{
		DrapeSourcePos pos;
		if(p.Token.FileHandle != NULL)
		{
			pos.file = p.Token.FileHandle->name();
			pos.offset = p.Token.FileHandle->tellg().offset;
		}
		else
			pos.offset = 0;
		pos.line = p.Token.Token_File_Pos.lineno;
		pos.column = p.Token.Token_Col_No;
		return pos;
	}

	static void ErrorAt(Parser& p, const DrapeSourcePos& pos, const std::string& message)
	{
		std::string text = "drape: " + message;
		p.messageFactory.ErrorAt(POV_EXCEPTION(kParseErr, text.c_str()), pos.file.c_str(), pos.line, pos.column,
		                         pos.offset, "%s", text.c_str());
	}

	static void WarningAt(Parser& p, const DrapeSourcePos& pos, const std::string& message)
	{
		std::string text = "drape: " + message;
		p.messageFactory.WarningAt(0, pos.file.c_str(), pos.line, pos.column, pos.offset, "%s", text.c_str());
	}

	// Any word counts, declared or not: a scene may #declare pin and
	// still write pin in a block.
	static bool IsWord(Parser& p)
	{
		TOKEN id = p.Token.Function_Id;
		if((id == FLOAT_TOKEN) || (id == STRING_LITERAL_TOKEN) || (p.Token.Token_String == NULL))
			return false;
		const char *name = (id == IDENTIFIER_TOKEN) ? "identifier" : p.Get_Token_String(id);
		return isalpha((unsigned char)name[0]) != 0;
	}

	static void Text(drape_token *tok, const char *text)
	{
		strncpy(tok->text, (text != NULL) ? text : "", DRAPE_TOKEN_TEXT - 1);
		tok->text[DRAPE_TOKEN_TEXT - 1] = '\0';
	}

	drape_status Failed(drape_error *err)
	{
		failure = std::current_exception();
		if(err != NULL)
		{
			err->code = DRAPE_E_INPUT;
			strcpy(err->message, "POV-Ray's parser failed");
		}
		return DRAPE_E_INPUT;
	}

	static drape_status Peek(void *user, drape_token *tok, drape_error *err)
	{
		DrapeReader& r = *(DrapeReader *)user;
		Parser& p = r.parser;
		try
		{
			p.Get_Token();
			DrapeSourcePos here = Here(p);
			r.positions.push_back(here);
			tok->pos.line = (int)here.line;
			tok->pos.column = (int)here.column;
			r.peeked = p.Token.Token_Id;
			switch(p.Token.Token_Id)
			{
				case END_OF_FILE_TOKEN:
					tok->kind = DRAPE_TOKEN_END;
					Text(tok, "");
					break;
				case LEFT_CURLY_TOKEN:
				case RIGHT_CURLY_TOKEN:
				case COMMA_TOKEN:
					tok->kind = DRAPE_TOKEN_PUNCT;
					Text(tok, p.Get_Token_String(p.Token.Token_Id));
					break;
				default:
					tok->kind = IsWord(p) ? DRAPE_TOKEN_WORD : DRAPE_TOKEN_OTHER;
					Text(tok, (p.Token.Token_String != NULL) ? p.Token.Token_String
					                                         : p.Get_Token_String(p.Token.Token_Id));
					break;
			}
			p.Unget_Token();
			return DRAPE_OK;
		}
		catch(...)
		{
			return r.Failed(err);
		}
	}

	// Braces go through Parse_Begin and Parse_End, which keep POV-Ray's
	// count of open braces.
	static drape_status Skip(void *user, drape_error *err)
	{
		DrapeReader& r = *(DrapeReader *)user;
		try
		{
			if(r.peeked == LEFT_CURLY_TOKEN)
				r.parser.Parse_Begin();
			else if(r.peeked == RIGHT_CURLY_TOKEN)
				r.parser.Parse_End();
			else
				r.parser.Get_Token();
			return DRAPE_OK;
		}
		catch(...)
		{
			return r.Failed(err);
		}
	}

	static drape_status Number(void *user, const char *, double *out, drape_error *err)
	{
		DrapeReader& r = *(DrapeReader *)user;
		try
		{
			*out = r.parser.Parse_Float();
			return DRAPE_OK;
		}
		catch(...)
		{
			return r.Failed(err);
		}
	}

	static drape_status Vector(void *user, const char *, double out[3], drape_error *err)
	{
		DrapeReader& r = *(DrapeReader *)user;
		try
		{
			VECTOR v;
			r.parser.Parse_Vector(v);
			out[0] = v[X];
			out[1] = v[Y];
			out[2] = v[Z];
			return DRAPE_OK;
		}
		catch(...)
		{
			return r.Failed(err);
		}
	}

	static drape_status String(void *user, const char *, char **out, drape_error *err)
	{
		DrapeReader& r = *(DrapeReader *)user;
		try
		{
			char *text = r.parser.Parse_C_String(true);
			*out = (char *)malloc(strlen(text) + 1);
			if(*out != NULL)
				strcpy(*out, text);
			POV_FREE(text);
			if(*out == NULL)
				throw std::bad_alloc();
			return DRAPE_OK;
		}
		catch(...)
		{
			return r.Failed(err);
		}
	}
};

void Parser::Parse_Drape()
{
	DrapeSourcePos at = DrapeReader::Here(*this); // the word 'drape'
	std::string message;
	if(sceneData->drape == NULL)
	{
		sceneData->drape = new DrapeEdits();
		if(!sceneData->drape->Load(message))
			DrapeReader::ErrorAt(*this, at, message);
	}
	std::string file = UCS2toASCIIString(at.file), dir;
	if(file.rfind('/') != std::string::npos)
		dir = file.substr(0, file.rfind('/'));
	DrapeReader reader(*this, sceneData->drape->NewBlock(at));
	DrapeSourcePos where;
	if(!sceneData->drape->ReadBlock(reader.Interface(), dir, message, where))
	{
		if(reader.failure)
			std::rethrow_exception(reader.failure);
		DrapeReader::ErrorAt(*this, where, message);
	}
}

// ---- the top-level objects, for scene bakes --------------------------------

// Parse_Frame, before a top-level object: where it starts, and its word.
void Parser::Drape_Object_Begin()
{
	DrapeObjectNote note;
	note.first = sceneData->objects.size();
	note.last = note.first;
	note.pos = DrapeReader::Here(*this);
	if(Token.Token_String != NULL)
		note.keyword = Token.Token_String;
	drapeObjects.list.push_back(note);
	drapeObjects.open = true;
	drapeObjects.innerObjects = 0;
}

// Parse_Frame, after Link_To_Frame: what the object became.
void Parser::Drape_Object_End()
{
	if(drapeObjects.open && !drapeObjects.list.empty())
		drapeObjects.list.back().last = sceneData->objects.size();
	drapeObjects.open = false;
}

// Parse_Object, at `object {`: the first one is the top-level object's own.
void Parser::Drape_Object_Inner()
{
	if(drapeObjects.open)
		drapeObjects.innerObjects++;
}

// Parse_Object, at an object identifier: `object { Name` names the
// top-level object, when nothing else came first.
void Parser::Drape_Object_Identifier()
{
	if(!drapeObjects.open || drapeObjects.list.empty() || (drapeObjects.innerObjects != 1))
		return;
	DrapeObjectNote& note = drapeObjects.list.back();
	if((note.keyword == "object") && note.identifier.empty() && (Token.Token_String != NULL))
		note.identifier = Token.Token_String;
	drapeObjects.innerObjects++;
}

// ---- a moving scene's reference frame ---------------------------------------

// The constructor: what the options set before anything is parsed, which
// the scene's #version may change (a reference parse starts from them).
void Parser::Drape_Init()
{
	drapeReference = false;
	drapeVersion = sceneData->languageVersion;
	drapeVersionSet = sceneData->languageVersionSet;
}

namespace
{

void Nothing()
{
}

// An animation's value as the front end declares it (frame_number, ...).
bool Declared(const SceneData& sd, const char *name, double& value)
{
	std::map<std::string, std::string>::const_iterator i = sd.declaredVariables.find(name);
	if((i == sd.declaredVariables.end()) || i->second.empty() || (i->second[0] == '"'))
		return false;
	value = atof(i->second.c_str());
	return true;
}

}

// The clock of the frame an animated scene is baked and solved at: its
// first frame's, as the front end computes it (in single precision).
// False where this frame is that one, or the render is no animation: its
// own parse is the reference.
bool Parser::Drape_Reference_Clock(DBL& clock) const
{
	double initial;
	if(!useClock || !Declared(*sceneData, "initial_clock", initial))
		return false;
	clock = (DBL)(float)initial;
	return clockValue != clock;
}

// Parses the scene again as it stands at the reference clock, into scene
// data of its own, as the front end would for that frame (its frame_number,
// the options' language version); quietly, since this frame's parse has
// said all there is.  Its blocks are read and left: this frame's are solved.
void Parser::Drape_Parse_Reference(DBL clock, shared_ptr<SceneData>& ref, std::vector<DrapeObjectNote>& notes)
{
	ref.reset(new SceneData());
	SceneData& r = *ref;
	const SceneData& s = *sceneData;
	r.sceneId = s.sceneId;
	r.backendAddress = s.backendAddress;
	r.frontendAddress = s.frontendAddress;
	r.languageVersion = drapeVersion;
	r.languageVersionSet = drapeVersionSet;
	r.warningLevel = s.warningLevel;
	r.inputFile = s.inputFile;
	r.headerFile = s.headerFile;
	r.defaultFileType = s.defaultFileType;
	r.clocklessAnimation = s.clocklessAnimation;
	r.splitUnions = s.splitUnions;
	r.removeBounds = s.removeBounds;
	r.boundingMethod = s.boundingMethod;
	r.outputAlpha = s.outputAlpha;
	if(!r.outputAlpha)
		r.backgroundColour = Colour(0.0);
	r.realTimeRaytracing = s.realTimeRaytracing;
	r.declaredVariables = s.declaredVariables;
	std::map<std::string, std::string>::iterator first = r.declaredVariables.find("initial_frame");
	if(first != r.declaredVariables.end())
		r.declaredVariables["frame_number"] = first->second;

	// on a thread of its own, as every parse: a task's thread holds the
	// messaging context its file requests go through
	Parser *parser = new Parser(ref, true, clock);
	TaskData *data = parser->GetDataPtr();
	parser->drapeReference = true;
	parser->Start(Nothing);
	try
	{
		while(!parser->IsDone())
		{
			Cooperate(); // a render stopped now stops it too
			Delay(2);
		}
	}
	catch(...)
	{
		parser->Stop();
		delete parser;
		delete (SceneThreadData *)data;
		throw;
	}
	parser->Stop();
	bool failed = parser->Failed();
	notes = parser->drapeObjects.list;
	delete parser;
	delete (SceneThreadData *)data;
	if(failed)
		Error("drape: the scene does not parse at its reference frame (clock %g), where it is baked", clock);
}

// ---- after the whole frame is parsed ----------------------------------------

namespace
{

// The cache of scene bakes: $DRAPE_CACHE, else drape-cache/ beside the
// scene; files are named after the scene and the scan's key.
std::string CachePrefix(const UCS2String& input)
{
	std::string scene = UCS2toASCIIString(input), dir = ".", stem = scene;
	if(scene.rfind('/') != std::string::npos)
	{
		dir = scene.substr(0, scene.rfind('/'));
		stem = scene.substr(scene.rfind('/') + 1);
	}
	if(stem.rfind('.') != std::string::npos && stem.rfind('.') > 0)
		stem = stem.substr(0, stem.rfind('.'));
	const char *env = getenv("DRAPE_CACHE");
	if((env != NULL) && (env[0] != '\0'))
		return std::string(env) + "/" + stem;
	return dir + "/drape-cache/" + stem;
}

}

// drape bake SCENE.pov runs povray-drape with $DRAPE_BAKE_OUTPUT: the scene
// is parsed as for a render, baked into that file, and the process ends
// there (0; 2 with a message when the bake fails), before any render.
// With $DRAPE_BAKE_ONLY=1 instead (drape farm's bake job), output is NULL:
// the bake its blocks want goes into the cache, or is found there, and
// the process ends the same way, before the solve, photons and render.
void Parser::Drape_Bake_Only(const char *output)
{
	std::string message, log;
	if(output == NULL && (sceneData->drape == NULL || !sceneData->drape->WantsSceneBake()))
		_exit(0); // every block names its bake: nothing to make
	if(sceneData->drape == NULL)
	{
		sceneData->drape = new DrapeEdits();
		if(!sceneData->drape->Load(message))
			Error("%s", message.c_str());
	}
	// drape farm's bake job: the frames' bake is the reference frame's
	shared_ptr<SceneData> ref = sceneData;
	std::vector<DrapeObjectNote> notes = drapeObjects.list;
	DBL clock = 0.0;
	if((output == NULL) && Drape_Reference_Clock(clock))
		Drape_Parse_Reference(clock, ref, notes);
	DrapeSceneSurfaces surfaces(ref, notes);
	if(surfaces.Count() == 0)
		Error("drape bake: the scene has no object the camera can see");
	bool ok = sceneData->drape->BakeScene(surfaces, getenv("DRAPE_BAKE_OPTIONS"), output,
	                                      output ? "" : CachePrefix(sceneData->inputFile), log, message);
	fflush(stdout);
	if(!ok)
	{
		fprintf(stderr, "drape: %s\n", message.c_str());
		fflush(stderr);
		_exit(2);
	}
	if(!log.empty())
		fprintf(stderr, "%s\n", log.c_str());
	fflush(stderr);
	_exit(0);
}

// When the lights are known: bake the scene where a block asks for it,
// then solve.  In an animation, the scene is baked as it stands at its
// reference frame, and the parts that moved since are found: edits ride
// on them.
void Parser::Drape_Solve()
{
	if(drapeReference)
		return;
	const char *output = getenv("DRAPE_BAKE_OUTPUT");
	if((output != NULL) && (output[0] != '\0'))
		Drape_Bake_Only(output);
	const char *only = getenv("DRAPE_BAKE_ONLY");
	if((only != NULL) && (strcmp(only, "1") == 0))
		Drape_Bake_Only(NULL);
	if(sceneData->drape == NULL)
		return;
	std::string message, log;
	DrapeSourcePos where;
	DrapeMotions motions;
	if(sceneData->drape->WantsSceneBake())
	{
		shared_ptr<SceneData> ref = sceneData;
		std::vector<DrapeObjectNote> notes = drapeObjects.list;
		DBL clock = 0.0;
		if(Drape_Reference_Clock(clock))
			Drape_Parse_Reference(clock, ref, notes);
		{
			DrapeSceneSurfaces surfaces(ref, notes);
			if(surfaces.Count() == 0)
				Error("drape: the scene has no object the camera can see, to bake");
			if(!sceneData->drape->BakeScene(surfaces, getenv("DRAPE_BAKE_OPTIONS"), NULL,
			                                CachePrefix(sceneData->inputFile), log, message))
				Error("drape: the scene's bake: %s", message.c_str());
		}
		if(!log.empty())
			fprintf(stderr, "%s\n", log.c_str());
		if(ref != sceneData)
			DrapeFindMotions(sceneData, drapeObjects.list, ref, notes, clock, motions);
	}
	if(!sceneData->drape->Follow(sceneData->objects, drapeObjects.list, motions, message, where))
		DrapeReader::ErrorAt(*this, where, message);
	// solutions are kept beside the scene's bake: a shot solves a block once
	if(!sceneData->drape->Solve((int)sceneData->lightSources.size(), sceneData->photonSettings.photonsEnabled,
	                            sceneData->radiositySettings.radiosityEnabled, CachePrefix(sceneData->inputFile), log,
	                            message, where))
		DrapeReader::ErrorAt(*this, where, message);
	if(!log.empty())
		fprintf(stderr, "%s\n", log.c_str());
	if(!sceneData->drape->BindObjects(sceneData->objects, drapeObjects.list, message, where))
		DrapeReader::ErrorAt(*this, where, message);
	sceneData->drape->SetMotions(motions);
	for(size_t i = 0; i < motions.warnings.size(); i++)
		DrapeReader::WarningAt(*this, sceneData->drape->BlockAt(0), motions.warnings[i]);
	for(size_t i = 0; i < sceneData->drape->WarningCount(); i++)
	{
		std::string warning = sceneData->drape->Warning(i, where);
		DrapeReader::WarningAt(*this, where, warning);
	}
}

}
